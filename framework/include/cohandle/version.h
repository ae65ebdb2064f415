#pragma once
// Version of the framework and of the plugin ABI.
//
// The plugin ABI is what a stage plugin is compiled against: the manifest layout
// (plugin/manifest.h), the stage interfaces and the value types they exchange.
// The host loads a plugin when its ABI major equals COHANDLE_PLUGIN_ABI_MAJOR and
// its minor is not newer than COHANDLE_PLUGIN_ABI_MINOR.
//
// 1.0: Segmenter. 1.1: Abstractor and Clusterer. 1.2: Propagator and Deformer.
#include <string>

#include "cohandle/export.h"

#define COHANDLE_PLUGIN_ABI_MAJOR 1
#define COHANDLE_PLUGIN_ABI_MINOR 2

namespace cohandle {

/// The framework's version, e.g. "0.1.0".
COHANDLE_EXPORT std::string version();

}  // namespace cohandle
