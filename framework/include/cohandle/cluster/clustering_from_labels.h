#pragma once
// clustering_from_labels: the Clustering every clusterer returns, from raw labels.
#include <vector>

#include "cohandle/export.h"
#include "cohandle/model/clustering.h"

namespace cohandle {

/// Packs `label` (one per entry of `surfaces`, any integers) as a Clustering: ids compacted to
/// [0, cluster_count) in order of first appearance, and `seed_clusters` the sorted ids of the
/// clusters holding a seed of two or more surfaces (`seed`, one id per surface; a seed of one
/// surface is not a seed that grew). Throws std::invalid_argument when the sizes differ.
COHANDLE_EXPORT Clustering clustering_from_labels(const std::vector<SurfaceRef>& surfaces, const std::vector<int>& label,
                                                  const std::vector<int>& seed);

/// Joins labels so that every group of `group` (one id per entry) has one label: labels of a
/// group's members are merged transitively, and the merged label is the smallest member label.
/// Returns the new labels (same size). Throws std::invalid_argument when the sizes differ.
COHANDLE_EXPORT std::vector<int> merge_labels_by_group(const std::vector<int>& label, const std::vector<int>& group);

}  // namespace cohandle
