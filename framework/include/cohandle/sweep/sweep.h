#pragma once
// Sweep: a grid of pipeline variants, each run in its own folder (docs/ablations.md).
//
// A sweep file names a pipeline and the keys to vary:
//
//   version: 1
//   name: clustering-small
//   pipeline: ../demo.yaml
//   set:  { output.segments: false }
//   grid:
//     stages.cluster.plugin: [constrained-mean-shift, gmm]
//     collection.count: [5, 10]
//   points:
//     - { stages.cluster.plugin: gmm, collection.count: 20 }
//   repeat: 2
//
// load_sweep validates the sweep file and every run's resolved pipeline before anything runs,
// and reports every problem at once with file:line:col (a grid value that the pipeline rejects
// is reported at the value in the sweep file).
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"

namespace cohandle {

class PluginHost;

/// One key path of a pipeline and the value it is set to (as `--set key.path=value`).
using Override = std::pair<std::string, nlohmann::json>;

/// One run of a sweep: one point of the grid (or of `points`), at one repeat.
struct SweepRun {
  int index = 0;          ///< 0-based position among all runs (points in grid order, repeats adjacent)
  int point = 0;          ///< 0-based point the run belongs to
  int repeat = 0;         ///< 0-based repeat of the point; its seed is the point's seed + repeat
  std::vector<Override> overrides;  ///< everything applied to the pipeline: `set`, the point's values, the seed
  nlohmann::json values;  ///< the point's own values (the swept keys), key path -> value
  unsigned long long seed = 1;      ///< the run's pipeline seed
  std::string folder;     ///< "<index>-<hash>", the run's folder name under the sweep's folder
  std::string pipeline_hash;  ///< hash of the run's resolved pipeline (output folder left out)

  /// The overrides as `--set` arguments, "key.path=value" with the value in JSON (= YAML) syntax.
  COHANDLE_EXPORT std::vector<std::string> set_arguments() const;
};

struct Sweep {
  std::string file;           ///< the sweep file, absolute
  std::string name;           ///< `name`, default the file's stem
  std::string pipeline_file;  ///< absolute path of the swept pipeline
  std::vector<std::string> keys;  ///< swept key paths, grid keys first then new keys of `points`, in file order
  std::vector<Override> set;  ///< `set`: applied to every run before the point's values
  int repeat = 1;             ///< runs per point
  int points = 0;             ///< number of points (runs = points * repeat)
  std::vector<SweepRun> runs;
};

/// Reads, expands and validates a sweep file: its own keys, then every run's pipeline through
/// load_pipeline with the run's overrides. Throws PipelineError (an InputError) with every
/// problem found, InputError when the file cannot be read.
COHANDLE_EXPORT Sweep load_sweep(const std::string& file, const PluginHost& host);

/// True when `file` reads as a sweep file (a YAML map with `pipeline:` and `grid:` or
/// `points:`), so that `cohandle validate` can check it as one; false for anything else,
/// including a file that cannot be read or parsed (load_pipeline then says why).
COHANDLE_EXPORT bool is_sweep_file(const std::string& file);

/// The grid's points in order: the first key varies slowest (nested loops in file order).
/// `grid` is key path -> non-empty list of values, in that order.
COHANDLE_EXPORT std::vector<std::vector<Override>> expand_grid(
    const std::vector<std::pair<std::string, std::vector<nlohmann::json>>>& grid);

/// An 8-hex-digit FNV-1a hash of a set of overrides; independent of their order.
COHANDLE_EXPORT std::string overrides_hash(const std::vector<Override>& overrides);

/// "<index>-<hash>" with the index zero-padded to the width of the largest index (at least 3).
COHANDLE_EXPORT std::string run_folder_name(int index, int total_runs, const std::vector<Override>& overrides);

/// "key=value, key=value" for messages; strings without quotes.
COHANDLE_EXPORT std::string describe_overrides(const std::vector<Override>& overrides);

/// The sweep as JSON (what `cohandle sweep --dry-run --json` prints and sweep.json starts from).
COHANDLE_EXPORT nlohmann::json to_json(const Sweep& sweep);

}  // namespace cohandle
