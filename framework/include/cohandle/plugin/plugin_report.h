#pragma once
// Human-readable text for `cohandle plugins list` and `cohandle plugins inspect NAME`.
#include <string>

#include "cohandle/export.h"
#include "cohandle/plugin/plugin_host.h"

namespace cohandle {

/// A table of the usable plugins (name, version, stages as `kind:name`, library), then the
/// broken libraries with their reasons, then the scan's warnings; sections without entries are
/// left out. When no plugin was found, the search path is listed so the user sees where the host
/// looked. Ends with a newline.
COHANDLE_EXPORT std::string format_plugin_list(const PluginHost& host);

/// The plugin's library, version, ABI and description, then for each stage its kind, name,
/// description and parameter table (name, type, default, range, unit, doc; an enum's range
/// lists its choices). Ends with a newline.
COHANDLE_EXPORT std::string format_plugin_inspect(const PluginInfo& plugin);

}  // namespace cohandle
