#pragma once
// Sub-surface clusters of one component (HS19 §4.1.1): surfaces joined when their Hausdorff
// distance is below the adaptive threshold D of HS19 Eq. 2.
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"

namespace cohandle {

/// HS19 Eq. 2 for every surface A = S_i of a set S, from the directed distances `h` (#S x #S,
/// h(i, j) = h(S_i, S_j); the diagonal is ignored):
///   D_i = (max_j h(i, j) + min_j h(i, j) + max_j h(j, i) + min_j h(j, i)) / 4,  j != i.
/// B_i ranges over the *other* surfaces: with A itself included every min would be 0. A set of
/// one surface gets D = 0 (nothing to join). Throws std::invalid_argument when `h` is not square.
COHANDLE_EXPORT Eigen::VectorXd hausdorff_thresholds(const Eigen::MatrixXd& h);

/// Sub-clusters of S: surfaces i and j are similar when H(S_i, S_j) = max(h(i, j), h(j, i)) <
/// scale * min(D_i, D_j) (D from hausdorff_thresholds; D depends on the surface it is computed
/// for, and a pair is similar only when each one passes its own), and sub-clusters are the
/// transitive closure of similarity. Returns #S ids numbered in order of first appearance.
/// Throws std::invalid_argument when `h` is not square or scale is not finite and > 0.
COHANDLE_EXPORT std::vector<int> hausdorff_subclusters(const Eigen::MatrixXd& h, double scale = 1.0);

}  // namespace cohandle
