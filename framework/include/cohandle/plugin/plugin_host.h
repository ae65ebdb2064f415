#pragma once
// PluginHost: finds, checks, loads and instantiates stage plugins.
//
// Libraries are scanned in a child process, so that a library that crashes or hangs while
// being loaded or asked for its manifest is reported as broken instead of taking the command
// down. Libraries that pass the scan are loaded into the host only when one of their stages is
// created, with RTLD_NOW (a missing symbol is a load error, not a mid-run crash), and stay
// loaded for the life of the process.
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"
#include "cohandle/params/param_schema.h"
#include "cohandle/stages/stage.h"

namespace cohandle {

struct StageInfo {
  StageKind kind = StageKind::Segment;
  std::string name;
  std::string description;
  ParamSchema schema;
};

struct PluginInfo {
  std::string name;
  std::string version;
  std::string description;
  std::string library_path;
  int abi_major = 0;
  int abi_minor = 0;
  std::vector<StageInfo> stages;
};

/// A library on the search path that is not a usable plugin, and why.
struct BrokenLibrary {
  std::string library_path;
  std::string reason;  ///< e.g. "plugin ABI 2.0, this host supports 1.0 (rebuild the plugin ...)"
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const StageInfo& s);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const PluginInfo& p);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const BrokenLibrary& b);

/// The search path: `cli_paths` (from --plugin-path, in order), then the entries of
/// COHANDLE_PLUGIN_PATH (':'-separated), then the plugin folder next to the running
/// executable (`<exe>/../lib/cohandle/plugins`, the build and install layouts), then the
/// configured install folder. Missing folders are kept; duplicates removed.
COHANDLE_EXPORT std::vector<std::string> plugin_search_path(const std::vector<std::string>& cli_paths);

class COHANDLE_EXPORT PluginHost {
 public:
  struct Options {
    std::vector<std::string> search_path;  ///< folders or library files, in priority order
    bool scan_in_child = true;             ///< false loads libraries in-process to scan them (tests)
    double scan_timeout_seconds = 10.0;    ///< a library whose scan takes longer is broken
  };

  /// Scans every library (`*.so`) in the search path. Never throws for a bad library: it is
  /// listed in broken() instead.
  explicit PluginHost(Options options);
  ~PluginHost();
  PluginHost(const PluginHost&) = delete;
  PluginHost& operator=(const PluginHost&) = delete;

  const std::vector<PluginInfo>& plugins() const;
  const std::vector<BrokenLibrary>& broken() const;
  /// Warnings found while scanning, e.g. a stage name provided by two plugins (the first on the
  /// search path wins).
  const std::vector<std::string>& warnings() const;

  /// The plugin providing stage `name` of `kind`, or nullptr.
  const PluginInfo* find_plugin(StageKind kind, const std::string& name) const;
  /// The stage's description, or nullptr.
  const StageInfo* find_stage(StageKind kind, const std::string& name) const;
  /// The plugin named `name` (the plugin's own name, not a stage's), or nullptr.
  const PluginInfo* find_plugin_by_name(const std::string& name) const;
  /// Names of all stages of `kind`, sorted (for "did you mean" and error messages).
  std::vector<std::string> stage_names(StageKind kind) const;

  /// Loads the providing library if needed and creates the stage with `params` (validated,
  /// defaults filled in). The returned object keeps its library loaded. Throws PluginError when
  /// the stage is unknown, the library fails to load, or the plugin's factory fails.
  std::shared_ptr<Stage> create(StageKind kind, const std::string& name, const nlohmann::json& params);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Loads `library` in this process, reads its manifest and returns it as JSON (the PluginInfo
/// fields); throws PluginError with the reason when it is not a usable plugin. This is what the
/// child process of a scan runs.
COHANDLE_EXPORT nlohmann::json read_plugin_manifest(const std::string& library);

}  // namespace cohandle
