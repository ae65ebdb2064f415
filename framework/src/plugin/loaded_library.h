#pragma once
// Private to libcohandle: the process-wide registry of plugin libraries loaded in-process.
#include <memory>
#include <string>

#include <boost/dll/shared_library.hpp>

#include "cohandle/plugin/manifest.h"

namespace cohandle::detail {

struct LoadedLibrary {
  std::shared_ptr<boost::dll::shared_library> library;  ///< never unloaded (see load_library)
  const cohandle_plugin_manifest* manifest = nullptr;    ///< ABI already checked
};

/// Loads `library` into this process with RTLD_NOW, once per file, and keeps it loaded for the
/// life of the process: objects made by a plugin may be held by statics that outlive every
/// PluginHost, and unloading code they point into would turn their destruction into a crash.
/// Throws PluginError(library, "", reason) when the library cannot be loaded.
std::shared_ptr<boost::dll::shared_library> load_library(const std::string& library);

/// load_library, then checks that the library exports the manifest symbol, calls it and checks
/// the manifest's ABI. Throws PluginError(library, "", reason) otherwise.
LoadedLibrary load_plugin_library(const std::string& library);

}  // namespace cohandle::detail
