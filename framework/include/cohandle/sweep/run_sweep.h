#pragma once
// run_sweep: runs every run of a sweep, each as its own `cohandle run` process.
//
// Each run goes to <out>/<index>-<hash>/: what `cohandle run` writes there (resolved.yaml,
// results.json, the products) plus point.json (index, values, overrides, seed, status, error,
// seconds) and log.txt (the run's output). A run that fails or crashes is recorded with its
// error and does not stop the others unless `fail_fast`. <out>/sweep.json lists every run and
// its status; it and point.json are written under a temporary name and renamed.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"
#include "cohandle/sweep/sweep.h"

namespace cohandle {

struct SweepOptions {
  std::string out_dir;     ///< the sweep's folder; empty: runs/<sweep name> under the working directory
  std::string executable;  ///< the cohandle command that runs each point (required)
  std::vector<std::string> plugin_paths;  ///< passed on as --plugin-path
  int jobs = 1;            ///< runs at the same time, >= 1
  int threads = 0;         ///< threads of each run; <= 0: all cores divided by jobs (at least 1)
  bool resume = false;     ///< skip runs whose folder holds a complete result of the same pipeline
  bool fail_fast = false;  ///< after the first failed run start no more (running ones finish)
  bool quiet = false;      ///< no progress output
  /// The stage cache the runs share (docs/cache.md): `cache_dir`, or <out>/cache when empty.
  std::string cache_dir;
  bool no_cache = false;   ///< the runs use no cache (each passed --no-cache)
  bool isolate = false;    ///< each run gets --isolate
  /// Shard `shard_index` of `shard_count` (docs/cluster.md): only the runs whose index modulo
  /// shard_count is shard_index, with `resume` implied (a finished shard does nothing on
  /// rerun); the shard's status goes to <out>/shard-<i>-of-<N>.json, not sweep.json, so that
  /// shards sharing the folder never overwrite each other. A final sweep with --resume then
  /// keeps every complete run and writes sweep.json. shard_count 1: the whole sweep.
  int shard_index = 0;
  int shard_count = 1;
};

struct SweepSummary {
  std::string out_dir;
  int runs = 0;
  int ok = 0;        ///< including reused
  int reused = 0;    ///< complete results kept by --resume
  int failed = 0;
  int not_run = 0;   ///< not started because of --fail-fast
  double seconds = 0;
  nlohmann::json sweep;  ///< the content of sweep.json
};

/// Runs the sweep. Throws InputError when the output folder cannot be used (it exists and is
/// not a sweep's folder, or a run's folder holds something else than a run) or an option is
/// out of range; a failing run is not an exception but a failed entry in the summary.
COHANDLE_EXPORT SweepSummary run_sweep(const Sweep& sweep, const SweepOptions& options);

/// A complete result: `folder` holds results.json and a point.json with status "ok" whose
/// pipeline_hash equals `pipeline_hash`.
COHANDLE_EXPORT bool has_complete_result(const std::string& folder, const std::string& pipeline_hash);

/// The summary printed at the end of a sweep: counts, time, folder, and each failed run with
/// the first line of its error.
COHANDLE_EXPORT std::string format_sweep_summary(const SweepSummary& summary);

}  // namespace cohandle
