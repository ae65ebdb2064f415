#pragma once
// The build's plugins, loaded once per test process, and typed stages made from them.
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "cohandle/plugin/plugin_host.h"
#include "build_paths.h"

namespace cohandle::test {

/// A host over the build's plugin folder (`library` empty) or over one of its libraries (e.g.
/// "libcohandle-fem.so", scanned in-process: quicker, for tests of one plugin). Kept for the life
/// of the process, as the plugins' libraries must be.
inline PluginHost& build_plugin_host(const std::string& library = "") {
  static std::map<std::string, std::unique_ptr<PluginHost>> hosts;
  std::unique_ptr<PluginHost>& h = hosts[library];
  if (!h) {
    PluginHost::Options o;
    if (library.empty()) {
      o.search_path = {COHANDLE_BUILD_PLUGIN_DIR};
    } else {
      o.search_path = {std::string(COHANDLE_BUILD_PLUGIN_DIR) + "/" + library};
      o.scan_in_child = false;
    }
    h = std::make_unique<PluginHost>(o);
  }
  return *h;
}

/// Stage `name` of `kind` from `host`, as interface T; throws std::runtime_error when the object
/// made is not a T.
template <class T>
std::shared_ptr<T> make_stage(PluginHost& host, StageKind kind, const std::string& name,
                              const nlohmann::json& params = nlohmann::json::object()) {
  auto stage = std::dynamic_pointer_cast<T>(host.create(kind, name, params));
  if (!stage) throw std::runtime_error("stage '" + name + "' is not a " + to_string(kind) + " stage");
  return stage;
}

}  // namespace cohandle::test
