#include "loaded_library.h"

#include <dlfcn.h>

#include <map>
#include <mutex>

#include <boost/filesystem/operations.hpp>

#include "cohandle/error.h"
#include "cohandle/plugin/plugin_host.h"

namespace cohandle::detail {

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, std::shared_ptr<boost::dll::shared_library>> libraries;  ///< by canonical path
};

Registry& registry() {
  // Deliberately leaked: destroying it at exit would unload libraries whose objects static
  // destructors still have to delete.
  static Registry* instance = new Registry;
  return *instance;
}

std::string canonical_or_given(const std::string& path) {
  boost::system::error_code ec;
  boost::filesystem::path canonical = boost::filesystem::canonical(path, ec);
  return ec ? path : canonical.string();
}

}  // namespace

std::shared_ptr<boost::dll::shared_library> load_library(const std::string& library) {
  const std::string key = canonical_or_given(library);
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.libraries.find(key);
  if (it != r.libraries.end()) return it->second;

  auto loaded = std::make_shared<boost::dll::shared_library>();
  boost::dll::fs::error_code ec;
  // A path without a folder would make dlopen search the system folders; plugins are always
  // named by their file.
  loaded->load(boost::dll::fs::path(key), boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local,
               ec);
  if (ec || !loaded->is_loaded()) {
    // Boost.DLL leaves the loader's own message (e.g. "undefined symbol: f") in dlerror.
    const char* loader_message = dlerror();
    throw PluginError(library, "",
                      "cannot be loaded: " + (loader_message ? std::string(loader_message) : ec.message()));
  }
  r.libraries.emplace(key, loaded);
  return loaded;
}

LoadedLibrary load_plugin_library(const std::string& library) {
  LoadedLibrary result;
  result.library = load_library(library);
  if (!result.library->has(COHANDLE_PLUGIN_MANIFEST_SYMBOL)) {
    throw PluginError(library, "", "not a cohandle plugin: no symbol " COHANDLE_PLUGIN_MANIFEST_SYMBOL);
  }
  using ManifestFunction = const cohandle_plugin_manifest*();
  ManifestFunction& manifest_function = result.library->get<ManifestFunction>(COHANDLE_PLUGIN_MANIFEST_SYMBOL);
  result.manifest = manifest_function();
  if (result.manifest == nullptr) {
    throw PluginError(library, "", COHANDLE_PLUGIN_MANIFEST_SYMBOL "() returned null");
  }
  std::string why;
  const cohandle_plugin_manifest& m = *result.manifest;
  // Within one major the fields after the version keep their places, so the plugin's name can be
  // read to say what to rebuild; across majors nothing after the version can be trusted.
  const std::string name =
      m.abi_major == COHANDLE_PLUGIN_ABI_MAJOR && m.name != nullptr ? std::string(m.name) : std::string();
  if (!abi_compatible(static_cast<int>(m.abi_major), static_cast<int>(m.abi_minor), &why, name)) {
    throw PluginError(library, "", why);
  }
  return result;
}

}  // namespace cohandle::detail
