#pragma once
// explain_runs: why two runs' stage keys differ (`cohandle explain RUN_A RUN_B`, docs/cache.md).
//
// Each run folder holds keys.json: every item (shape[<id>], segment, abstract[<id>], cluster,
// learn, propagate[<task>], deform[<task>]) with its key and the key's components. For every
// stage the report says which items kept their key and, for a changed one, which components
// differ ("deform: plugin fem -> arap", "cluster: params.bandwidth 0.1 -> 0.2") and, when only
// its inputs changed, the upstream change they come from ("abstract[car-03]: input segmentation
// changed (because segment: params.angle 30 -> 40)"), so a change is traced to its origin.
#include <string>
#include <vector>

#include "cohandle/export.h"

namespace cohandle {

struct RunComparison {
  std::vector<std::string> origins;  ///< the changes everything else follows from, e.g. "segment: params.angle 30 -> 40"
  std::vector<std::string> lines;    ///< per stage: same / changed, and per changed item why
  int same = 0, changed = 0, added = 0, removed = 0;  ///< items
};

/// Compares the keys.json of the two run folders. Throws InputError when a folder is not a run
/// (no results.json), has no keys.json (a run of a cohandle without the cache) or it is unreadable.
COHANDLE_EXPORT RunComparison compare_runs(const std::string& run_a, const std::string& run_b);

/// The report `cohandle explain` prints.
COHANDLE_EXPORT std::string format_run_comparison(const RunComparison& comparison);

}  // namespace cohandle
