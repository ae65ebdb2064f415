// JSON form of the plugin descriptions; also the format a scan's child process answers in.
#include <optional>
#include <stdexcept>

#include "cohandle/plugin/plugin_host.h"
#include "../model/eigen_json.h"

namespace cohandle {

void to_json(nlohmann::json& j, const StageInfo& s) {
  j = nlohmann::json{{"kind", to_string(s.kind)}, {"name", s.name}, {"description", s.description},
                     {"schema", s.schema}};
}

void to_json(nlohmann::json& j, const PluginInfo& p) {
  j = nlohmann::json{{"name", p.name},
                     {"version", p.version},
                     {"description", p.description},
                     {"library", p.library_path},
                     {"abi", {{"major", p.abi_major}, {"minor", p.abi_minor}}},
                     {"stages", p.stages}};
}

void to_json(nlohmann::json& j, const BrokenLibrary& b) {
  j = nlohmann::json{{"library", b.library_path}, {"reason", b.reason}};
}

void from_json(const nlohmann::json& j, StageInfo& s) {
  const std::string kind_name = j.at("kind").get<std::string>();
  std::optional<StageKind> kind = stage_kind_from_string(kind_name);
  if (!kind) throw std::invalid_argument("unknown stage kind '" + kind_name + "'");
  s.kind = *kind;
  s.name = j.at("name").get<std::string>();
  s.description = j.at("description").get<std::string>();
  s.schema = j.at("schema").get<ParamSchema>();
}

void from_json(const nlohmann::json& j, PluginInfo& p) {
  p.name = j.at("name").get<std::string>();
  p.version = j.at("version").get<std::string>();
  p.description = j.at("description").get<std::string>();
  p.library_path = j.at("library").get<std::string>();
  p.abi_major = detail::int_from_json(j.at("abi").at("major"));
  p.abi_minor = detail::int_from_json(j.at("abi").at("minor"));
  p.stages = j.at("stages").get<std::vector<StageInfo>>();
}

}  // namespace cohandle
