#pragma once
// The curvature features of HS19 §4.1.1: a histogram of a surface's normalised vertex
// curvatures and the means of its most frequent bins.
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"

namespace cohandle {

struct CurvatureHistogram {
  std::vector<int> counts;     ///< #bins vertex counts, bin b covering [-1 + 2b/bins, -1 + 2(b+1)/bins)
  std::vector<int> top_bins;   ///< the `top` most frequent bins, by decreasing count, ties by lower bin
  Eigen::VectorXd top_means;   ///< #top mean value in each of top_bins (k1 k2 k3 of HS19); 0 for an empty bin
};

/// Histogram of `values` (normalised curvatures, HS19 Eq. 3.2) over [-1, 1] in `bins` equal bins
/// (HS19: 10; 1 falls in the last bin, values outside [-1, 1] are clamped into it), and the mean
/// of the values in each of its `top` most frequent bins (HS19: 3). A bin no value fell in
/// (fewer distinct occupied bins than `top`) contributes 0, the centre of the range, so the
/// features are never NaN. Throws std::invalid_argument when bins < 1, top < 1 or top > bins.
COHANDLE_EXPORT CurvatureHistogram curvature_histogram(const Eigen::VectorXd& values, int bins = 10, int top = 3);

}  // namespace cohandle
