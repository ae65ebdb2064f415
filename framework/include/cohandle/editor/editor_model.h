#pragma once
// EditorModel: what every client of the interactive editor shares (docs/editor.md): the analysis
// of one pipeline (collection, segmentation, co-constrained abstractions, handle model), the
// propagate and deform stages to make per client, and the propagation options.
//
// It is built once by `cohandle serve` and never changes afterwards, so that any number of
// EditorSessions may read it at the same time.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/pipeline/pipeline.h"
#include "cohandle/pipeline/run_pipeline.h"
#include "cohandle/propagate/propagation_options.h"
#include "cohandle/stages/deformer.h"
#include "cohandle/stages/propagator.h"

namespace cohandle {

class PluginHost;

struct EditorModel {
  std::string pipeline_name;
  AnalysisResult analysis;
  std::vector<std::string> shape_ids;  ///< Collection ids, in collection order
  std::string propagate_plugin;        ///< the propagate stage's name, e.g. "lp"
  std::string deform_plugin;           ///< the deform stage's name, e.g. "fem"
  PropagationOptions propagation;      ///< the pipeline's stages.propagation
  unsigned long long seed = 1;         ///< the propagation's seed (options.seed, else the pipeline's)
  /// The pipeline's semantic parameters (HS19, its `semantic:` section) as a JSON list of {name,
  /// handle (a handle name or glob), dof}; empty when the pipeline defines none.
  nlohmann::json semantic = nlohmann::json::array();
  /// Makes a fresh propagator / deformer stage object (one per client, so that clients never
  /// share a stage's state). Thread-safe.
  std::function<std::shared_ptr<Propagator>()> make_propagator;
  std::function<std::shared_ptr<Deformer>()> make_deformer;
};

struct EditorModelOptions {
  int threads = 0;        ///< analysis threads; <= 0: all cores
  bool quiet = false;     ///< no progress output
  std::string cache_dir;  ///< the stage cache (docs/cache.md); empty: none
};

/// Runs (or loads from the stage cache) the pipeline's analysis — segment, abstract, cluster,
/// learn; its tasks are not run — in a temporary folder that is removed afterwards, and keeps
/// the results in memory. `host` must outlive the returned model (its stages are made from it).
/// Throws InputError when the pipeline has no cluster, propagate or deform stage (naming the
/// missing one and how to add it), or as run_pipeline does; PluginError when a stage fails.
COHANDLE_EXPORT std::shared_ptr<const EditorModel> make_editor_model(const Pipeline& pipeline, PluginHost& host,
                                                                     const EditorModelOptions& options);

}  // namespace cohandle
