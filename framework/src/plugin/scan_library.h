#pragma once
// Private to libcohandle: reading one library's manifest for a PluginHost scan.
#include <optional>
#include <string>

#include "cohandle/plugin/plugin_host.h"

namespace cohandle::detail {

/// Either the plugin, or why the library is not a usable one.
struct ScanResult {
  std::optional<PluginInfo> plugin;
  std::string reason;  ///< set when `plugin` is empty
};

/// Reads the manifest in this process; every exception becomes a reason. A library that
/// crashes or hangs takes this process with it.
ScanResult scan_library_in_process(const std::string& library);

/// Reads the manifest in a forked child, so that a library that crashes, hangs (longer than
/// `timeout_seconds`) or exits while being loaded is reported instead of harming this process.
ScanResult scan_library_in_child(const std::string& library, double timeout_seconds);

}  // namespace cohandle::detail
