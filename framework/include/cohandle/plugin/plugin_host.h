#pragma once
// PluginHost: finds, checks, loads and instantiates stage plugins.
//
// Libraries are scanned in a child process, so that a library that crashes or hangs while
// being loaded or asked for its manifest is reported as broken instead of taking the command
// down. Libraries that pass the scan are loaded into the host only when one of their stages is
// created, with RTLD_NOW (a missing symbol is a load error, not a mid-run crash), and stay
// loaded for the life of the process.
#include <exception>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/error.h"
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

/// `kind` is written as its name ("segment", ...), `schema` as the ParamSchema JSON.
COHANDLE_EXPORT void to_json(nlohmann::json& j, const StageInfo& s);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const PluginInfo& p);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const BrokenLibrary& b);
/// The inverse of to_json; throws nlohmann::json::exception on a missing or mistyped field and
/// std::invalid_argument on an unknown stage kind.
COHANDLE_EXPORT void from_json(const nlohmann::json& j, StageInfo& s);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, PluginInfo& p);

/// Whether a plugin compiled against ABI `major`.`minor` can be loaded by this host: the major
/// must equal COHANDLE_PLUGIN_ABI_MAJOR and the minor must not be newer than
/// COHANDLE_PLUGIN_ABI_MINOR (a host understands every older minor of its major). When not,
/// `why` (if non-null) receives a reason naming both versions and what to rebuild (the plugin
/// `plugin_name`, when given, against this cohandle's SDK, whose version it names).
COHANDLE_EXPORT bool abi_compatible(int major, int minor, std::string* why, const std::string& plugin_name = "");

/// The search path: `cli_paths` (from --plugin-path, in order), then the entries of
/// COHANDLE_PLUGIN_PATH (':'-separated), then the plugin folders next to the running
/// executable (`<exe>/../lib/cohandle/plugins`, the build layout, and the installed plugin folder
/// relative to the installed command, which are the same folder unless the install's libdir is
/// not "lib"), then the configured install folder. Missing folders are kept; duplicates removed (entries naming the
/// same folder are one, the first is kept as written). Entries are folders (every `*.so`
/// directly inside is scanned, in name order) or library files.
COHANDLE_EXPORT std::vector<std::string> plugin_search_path(const std::vector<std::string>& cli_paths);

class COHANDLE_EXPORT PluginHost {
 public:
  struct COHANDLE_EXPORT Options {
    std::vector<std::string> search_path;  ///< folders or library files, in priority order
    /// false loads libraries in-process to scan them (tests): a library that crashes or hangs
    /// while loading then takes the process with it.
    bool scan_in_child = true;
    double scan_timeout_seconds = 10.0;    ///< a library whose scan takes longer is broken; > 0, finite

    /// False, with the option's name, value and bound in `why`, when an option is out of range.
    bool is_valid(std::string* why) const;
  };

  /// Scans every library (`*.so`) in the search path. Never throws for a bad library: it is
  /// listed in broken() instead. Throws std::invalid_argument when `options` is not valid.
  /// Scanning forks; construct the host before starting worker threads (a lock another thread
  /// holds at fork time stays held in the child, and the scan of that library would time out).
  explicit PluginHost(Options options);
  ~PluginHost();
  PluginHost(const PluginHost&) = delete;
  PluginHost& operator=(const PluginHost&) = delete;

  const std::vector<PluginInfo>& plugins() const;
  const std::vector<BrokenLibrary>& broken() const;
  /// Warnings found while scanning, e.g. a stage name provided by two plugins (the first on the
  /// search path wins).
  const std::vector<std::string>& warnings() const;
  /// The search path this host scanned (Options::search_path).
  const std::vector<std::string>& search_path() const;

  /// The plugin providing stage `name` of `kind`, or nullptr.
  const PluginInfo* find_plugin(StageKind kind, const std::string& name) const;
  /// The stage's description, or nullptr.
  const StageInfo* find_stage(StageKind kind, const std::string& name) const;
  /// The plugin named `name` (the plugin's own name, not a stage's), or nullptr.
  const PluginInfo* find_plugin_by_name(const std::string& name) const;
  /// Names of all stages of `kind`, sorted (for "did you mean" and error messages).
  std::vector<std::string> stage_names(StageKind kind) const;

  /// Loads the providing library if needed and creates the stage with `params`, a JSON object
  /// already validated against the stage's schema (null counts as {}; defaults of absent keys
  /// are filled in from the schema). The returned object is of the requested kind (cast it with
  /// std::dynamic_pointer_cast<Segmenter>, ...), keeps its library loaded and may outlive this
  /// host. Throws PluginError when the stage is unknown (its plugin() is then "(none)" and the
  /// message lists the known stages of `kind`), `params` is neither null nor an object, the
  /// library fails to load, or the plugin's factory fails or returns an object of another kind.
  std::shared_ptr<Stage> create(StageKind kind, const std::string& name, const nlohmann::json& params);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Loads `library` in this process, reads its manifest and returns it as JSON (the PluginInfo
/// fields); throws PluginError with the reason when it is not a usable plugin. This is what the
/// child process of a scan runs.
COHANDLE_EXPORT nlohmann::json read_plugin_manifest(const std::string& library);

/// Runs `fn()`, a call into plugin code for stage `stage` of plugin `plugin`, and returns its
/// result. InputError (a plugin reporting bad user input) and PluginError pass through
/// unchanged; any other exception becomes a PluginError naming the plugin, the stage and the
/// exception's message, so that no plugin exception reaches the user unconverted.
///
///   Segmentation s = call_stage(info->name, "given-labels", [&] { return seg.segment(c, ctx); });
template <class F>
auto call_stage(const std::string& plugin, const std::string& stage, F&& fn) -> decltype(std::forward<F>(fn)()) {
  try {
    return std::forward<F>(fn)();
  } catch (const InputError&) {
    throw;
  } catch (const PluginError&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginError(plugin, stage, e.what());
  } catch (...) {
    throw PluginError(plugin, stage, "unknown exception");
  }
}

}  // namespace cohandle
