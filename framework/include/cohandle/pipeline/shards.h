#pragma once
// Shards of a run (docs/cluster.md): the per-shape stages of a pipeline split over processes
// (`cohandle run --shard i/N`, MPI ranks, Slurm array tasks) that share one stage cache; a run
// without a shard then finds every per-shape result cached and runs the collection-wide stages.
#include <cstddef>
#include <string>
#include <vector>

#include "cohandle/export.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/pipeline/run_pipeline.h"

namespace cohandle {

class PluginHost;

/// Shard `index` of `count` (0 <= index < count).
struct COHANDLE_EXPORT ShardSpec {
  int index = 0;
  int count = 1;
};

/// Reads "i/N" (0 <= i < N, N >= 1). Throws InputError naming `option` and the fix otherwise.
COHANDLE_EXPORT ShardSpec parse_shard(const std::string& text, const std::string& option = "--shard");

/// The shard of each item, balanced by `sizes` (any additive cost, e.g. a shape's faces):
/// items in decreasing size (ties: lower index first) each go to the shard with the smallest
/// total so far (ties: lower shard). Deterministic; every shard gets an item when there are at
/// least `count`. Throws InputError when count < 1.
COHANDLE_EXPORT std::vector<int> assign_shards(const std::vector<std::size_t>& sizes, int count);

struct ShardSummary {
  ShardSpec shard;
  std::size_t shapes = 0;    ///< shapes of this shard
  std::size_t computed = 0;  ///< abstractions computed now
  std::size_t loaded = 0;    ///< abstractions found in the cache
  bool segment_cached = false;   ///< the segmentation was loaded, not computed
  bool already_complete = false;  ///< the shard's marker was in the cache: nothing was done
  double seconds = 0.0;
  std::vector<std::string> shape_ids;  ///< the shard's shapes, in collection order
};

/// Runs shard `shard` of the pipeline's per-shape stages against the stage cache of
/// `options.cache_dir` (required): loads the collection, computes or loads the segmentation
/// (a collection-wide stage: every shard asks for the same entry), then abstracts this shard's
/// shapes (assign_shards over face counts), each stored in the cache as it finishes, and last
/// stores the shard's marker. A shard whose marker is cached returns at once with
/// already_complete; a shard killed part-way keeps the shapes it finished, and its rerun computes
/// only the others. Writes no output folder. Throws InputError without a cache, as run_pipeline
/// otherwise.
COHANDLE_EXPORT ShardSummary run_shard(const Pipeline& pipeline, PluginHost& host, const RunOptions& options,
                                       const ShardSpec& shard);

/// One line: "shard 0/4: 250 shapes (12 computed, 238 cached), segmentation cached, 3.2 s".
COHANDLE_EXPORT std::string format_shard_summary(const ShardSummary& summary);

}  // namespace cohandle
