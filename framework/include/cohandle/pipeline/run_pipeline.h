#pragma once
// run_pipeline: runs a validated pipeline and writes its results.
//
// Everything is written into a temporary folder next to the output folder, which is renamed
// into place only when the run succeeds: a failed run leaves nothing behind. Per-shape work
// runs on `threads` threads with results that do not depend on the thread count.
#include <string>

#include <nlohmann/json.hpp>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/collection.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/pipeline/pipeline.h"

namespace cohandle {

/// What the analysis of a run produced, in memory, for callers that go on working with it (the
/// interactive editor, docs/editor.md). Filled only when the pipeline has a cluster stage.
struct AnalysisResult {
  Collection collection;                    ///< shapes in the normalised frame
  Segmentation segmentation;
  std::vector<Abstraction> co_constrained;  ///< per shape, the learned (co-constrained) abstraction
  HandleModel model;
};

struct RunOptions {
  std::string out_dir;  ///< overrides Pipeline::output.dir when not empty
  int threads = 0;      ///< <= 0: all cores
  bool quiet = false;   ///< no progress output
  /// The stage cache's folder (docs/cache.md); empty: no cache, every stage computes.
  /// `cohandle run` resolves it with resolve_cache_folder (cohandle/cache/stage_cache.h).
  std::string cache_dir;
  /// Run every plugin call in a child process of its own (`--isolate`): a plugin that crashes
  /// or outlives its stage's time_limit loses only that process and the run reports it
  /// (docs/reliability.md, "Plugin faults"). Per-shape calls then run one at a time.
  bool isolate = false;
  /// When not null, receives the run's collection, segmentation, co-constrained abstractions and
  /// handle model once the learn step is done (also when loaded from the cache).
  AnalysisResult* analysis = nullptr;
};

struct RunSummary {
  std::string out_dir;   ///< where the results are
  nlohmann::json results;  ///< the content of results.json
};

/// Runs every stage (loading each result from the cache when `options.cache_dir` holds it) and
/// writes the products, resolved.yaml, keys.json and results.json into the output folder.
/// Throws InputError (bad collection, output folder not usable), PluginError (a stage failed).
COHANDLE_EXPORT RunSummary run_pipeline(const Pipeline& pipeline, PluginHost& host, const RunOptions& options);

/// Loads the pipeline's collection (generated or read from its folder), shapes normalised.
COHANDLE_EXPORT Collection load_collection(const CollectionSpec& spec, int threads, bool quiet);

}  // namespace cohandle
