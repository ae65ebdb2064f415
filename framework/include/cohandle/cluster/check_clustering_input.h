#pragma once
// check_clustering_input: the consistency a clusterer relies on in what the host prepared.
#include "cohandle/export.h"
#include "cohandle/stages/clusterer.h"

namespace cohandle {

/// Throws InputError unless `input.features` is #surfaces x 15 and finite, and `input.seed`
/// has one id in [0, seed_count) per surface.
COHANDLE_EXPORT void check_clustering_input(const ClusteringInput& input);

}  // namespace cohandle
