#include <set>
#include <utility>

#include "cohandle/plugin/plugin_host.h"
#include "cohandle/version.h"
#include "loaded_library.h"

namespace cohandle {

namespace {

std::string abi_string(int major, int minor) { return std::to_string(major) + "." + std::to_string(minor); }

std::string text_or_empty(const char* s) { return s ? std::string(s) : std::string(); }

std::string known_kinds() {
  std::string list;
  for (StageKind k : {StageKind::Segment, StageKind::Abstract, StageKind::Cluster, StageKind::Propagate,
                      StageKind::Deform}) {
    list += (list.empty() ? "" : ", ") + to_string(k);
  }
  return list;
}

StageInfo read_stage(const std::string& plugin, std::uint32_t index, const cohandle_stage_entry& entry) {
  StageInfo stage;
  stage.name = text_or_empty(entry.name);
  if (stage.name.empty()) {
    throw PluginError(plugin, "", "stage #" + std::to_string(index) + " has no name");
  }
  const std::string kind = text_or_empty(entry.kind);
  std::optional<StageKind> parsed_kind = stage_kind_from_string(kind);
  if (!parsed_kind) {
    throw PluginError(plugin, stage.name, "unknown stage kind '" + kind + "' (known: " + known_kinds() + ")");
  }
  stage.kind = *parsed_kind;
  stage.description = text_or_empty(entry.description);
  try {
    stage.schema = nlohmann::json::parse(text_or_empty(entry.schema_json)).get<ParamSchema>();
  } catch (const std::exception& e) {
    throw PluginError(plugin, stage.name, std::string("invalid parameter schema: ") + e.what());
  }
  std::string why;
  if (!stage.schema.is_valid(&why)) throw PluginError(plugin, stage.name, "invalid parameter schema: " + why);
  return stage;
}

}  // namespace

bool abi_compatible(int major, int minor, std::string* why, const std::string& plugin_name) {
  const std::string host = abi_string(COHANDLE_PLUGIN_ABI_MAJOR, COHANDLE_PLUGIN_ABI_MINOR);
  const std::string plugin = abi_string(major, minor);
  std::string problem;
  std::string remedy;
  if (major != COHANDLE_PLUGIN_ABI_MAJOR) {
    problem = "plugin ABI " + plugin + ", this host supports " + host + " (major versions differ: a host loads only " +
              "plugins of its own major, minor " + std::to_string(COHANDLE_PLUGIN_ABI_MINOR) + " or older)";
  } else if (minor > COHANDLE_PLUGIN_ABI_MINOR) {
    problem = "plugin ABI " + plugin + " is newer than this host's " + host +
              " (the plugin may rely on interfaces this host lacks)";
    remedy = ", or use a cohandle whose plugin ABI is " + plugin + " or newer";
  } else {
    return true;
  }
  if (why) {
    const std::string what = plugin_name.empty() ? "the plugin" : "the plugin ('" + plugin_name + "')";
    *why = problem + "; rebuild " + what + " against the SDK of this cohandle (" + version() + ", plugin ABI " + host +
           ")" + remedy;
  }
  return false;
}

nlohmann::json read_plugin_manifest(const std::string& library) {
  const cohandle_plugin_manifest& m = *detail::load_plugin_library(library).manifest;

  PluginInfo info;
  info.library_path = library;
  info.abi_major = static_cast<int>(m.abi_major);
  info.abi_minor = static_cast<int>(m.abi_minor);
  info.name = text_or_empty(m.name);
  if (info.name.empty()) throw PluginError(library, "", "the manifest has no plugin name");
  info.version = text_or_empty(m.version);
  info.description = text_or_empty(m.description);
  if (m.error != nullptr) throw PluginError(info.name, "", std::string("could not register its stages: ") + m.error);
  if (m.create_stage == nullptr || m.destroy_stage == nullptr) {
    throw PluginError(info.name, "", "the manifest lacks create_stage or destroy_stage");
  }
  if (m.stage_count > 0 && m.stages == nullptr) {
    throw PluginError(info.name, "", "the manifest declares stages but has no stage table");
  }

  std::set<std::pair<StageKind, std::string>> seen;
  for (std::uint32_t i = 0; i < m.stage_count; ++i) {
    StageInfo stage = read_stage(info.name, i, m.stages[i]);
    if (!seen.emplace(stage.kind, stage.name).second) {
      throw PluginError(info.name, stage.name, "registered twice as a " + to_string(stage.kind) + " stage");
    }
    info.stages.push_back(std::move(stage));
  }
  return info;
}

}  // namespace cohandle
