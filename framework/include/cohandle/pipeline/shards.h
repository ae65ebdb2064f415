#pragma once
// Shards of a run (docs/cluster.md): the per-shape stages of a pipeline split over processes
// (`cohandle run --shard i/N`, MPI ranks, Slurm array tasks) that share one stage cache; a run
// without a shard then finds every per-shape result cached and runs the collection-wide stages.
// A pipeline with tasks has two more phases: the collection-wide stages once into the cache
// (`--phase learn`), then the tasks' per-model work (edit plans, deformer preparation and
// deformations) sharded by model (`--shard i/N --phase tasks`).
#include <cstddef>
#include <string>
#include <vector>

#include "cohandle/export.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/pipeline/run_pipeline.h"

namespace cohandle {

class PluginHost;

/// What a shard does: the per-shape stages of its shapes (segment, abstract), the
/// collection-wide stages (one process: seeds, cluster, learn), or the tasks' work on its models.
enum class ShardPhase { Shapes, Learn, Tasks };

/// "shapes", "learn" or "tasks".
COHANDLE_EXPORT std::string to_string(ShardPhase phase);

/// Reads "shapes", "learn" or "tasks". Throws InputError naming `option` and the choices otherwise.
COHANDLE_EXPORT ShardPhase parse_shard_phase(const std::string& text, const std::string& option = "--phase");

/// Shard `index` of `count` (0 <= index < count) of phase `phase`. A Learn shard is 0/1.
struct COHANDLE_EXPORT ShardSpec {
  int index = 0;
  int count = 1;
  ShardPhase phase = ShardPhase::Shapes;
};

/// True when the pipeline's tasks do per-model work that the Tasks phase shards: a propagate
/// stage and a task other than `reconstruct` (whose result is not cached).
COHANDLE_EXPORT bool has_task_phase(const Pipeline& pipeline);

/// Reads "i/N" (0 <= i < N, N >= 1). Throws InputError naming `option` and the fix otherwise.
COHANDLE_EXPORT ShardSpec parse_shard(const std::string& text, const std::string& option = "--shard");

/// The shard of each item, balanced by `sizes` (any additive cost, e.g. a shape's faces):
/// items in decreasing size (ties: lower index first) each go to the shard with the smallest
/// total so far (ties: lower shard). Deterministic; every shard gets an item when there are at
/// least `count`. Throws InputError when count < 1.
COHANDLE_EXPORT std::vector<int> assign_shards(const std::vector<std::size_t>& sizes, int count);

struct ShardSummary {
  ShardSpec shard;
  std::size_t shapes = 0;    ///< shapes (Tasks: models) of this shard
  std::size_t computed = 0;  ///< Shapes: abstractions computed now; Tasks: edits (deformations, or plans without a deform stage)
  std::size_t loaded = 0;    ///< the same found in the cache
  bool segment_cached = false;   ///< the segmentation was loaded, not computed
  bool learn_cached = false;     ///< Learn, Tasks: the learned model was loaded, not computed
  bool already_complete = false;  ///< Shapes: the shard's marker was in the cache: nothing was done
  double seconds = 0.0;
  std::vector<std::string> shape_ids;  ///< the shard's shapes (Tasks: models), in collection order
};

/// Runs shard `shard` against the stage cache of `options.cache_dir` (required).
///
/// Shapes: the pipeline's per-shape stages against the stage cache of
/// `options.cache_dir` (required): loads the collection, computes or loads the segmentation
/// (a collection-wide stage: every shard asks for the same entry), then abstracts this shard's
/// shapes (assign_shards over face counts), each stored in the cache as it finishes, and last
/// stores the shard's marker. A shard whose marker is cached returns at once with
/// already_complete; a shard killed part-way keeps the shapes it finished, and its rerun computes
/// only the others.
///
/// Learn: every stage up to learn, per-shape results loaded from the cache (or computed), each
/// stored; no task is run. Tasks: the same stages (loaded once Learn has run), then every task
/// item whose model is this shard's (the same balanced assignment as Shapes): its edit plan and,
/// with a deform stage, the deformer's preparation and the deformation, each stored as it
/// finishes. A task shard killed part-way keeps the edits it finished; its rerun computes only the
/// others (a finished shard computes nothing). `reconstruct` tasks are left to the final run.
///
/// Writes no output folder. Throws InputError without a cache or with a Learn shard other than
/// 0/1, as run_pipeline otherwise.
COHANDLE_EXPORT ShardSummary run_shard(const Pipeline& pipeline, PluginHost& host, const RunOptions& options,
                                       const ShardSpec& shard);

/// One line: "shard 0/4: 250 shapes (12 computed, 238 cached), segmentation cached, 3.2 s";
/// "learn: collection-wide stages computed, 9.1 s"; "tasks shard 1/4: 250 models, 40 edits (40
/// computed, 0 cached), 12.0 s".
COHANDLE_EXPORT std::string format_shard_summary(const ShardSummary& summary);

}  // namespace cohandle
