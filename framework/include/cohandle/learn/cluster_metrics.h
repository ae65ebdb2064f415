#pragma once
// Agreement of a clustering with ground-truth labels.
#include <vector>

#include "cohandle/export.h"

namespace cohandle {

/// Share of items whose predicted cluster maps to their true label under the one-to-one mapping
/// of clusters to labels that maximises the number of such items (Hungarian matching on the
/// contingency table). `predicted` and `truth` have one non-negative id per item. 1 for an
/// empty input. Clusters beyond the number of labels (or labels beyond clusters) match nothing.
COHANDLE_EXPORT double clustering_accuracy(const std::vector<int>& predicted, const std::vector<int>& truth);

/// Adjusted Rand index (Hubert & Arabie): 1 for identical partitions, about 0 for random ones.
/// Defined as 1 when both partitions put every item alone or all items together (no pair
/// statistics to compare).
COHANDLE_EXPORT double adjusted_rand_index(const std::vector<int>& predicted, const std::vector<int>& truth);

/// The assignment of rows to columns maximising the total of `weight` (#rows x #cols, any
/// sizes); result[r] is the column of row r or -1. Hungarian algorithm, O(n^3).
COHANDLE_EXPORT std::vector<int> max_weight_assignment(const std::vector<std::vector<double>>& weight);

}  // namespace cohandle
