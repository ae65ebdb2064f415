#pragma once
// Mean shift with the kernel of HS19 Eq. 4 over feature vectors, with must-link groups (the
// sub-surface clusters of HS19 §4.1.1) kept whole.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/cluster/constrained_mean_shift.h"
#include "cohandle/export.h"

namespace cohandle {

enum class Hs19Kernel {
  Exponential,  ///< K(d) = exp(-|d| / h): HS19 Eq. 4 as printed (h = 1)
  Gaussian,     ///< K(d) = exp(-|d|^2 / h^2): the kernel of the journal version of HS19 (h = 1)
};

struct COHANDLE_EXPORT Hs19MeanShiftOptions {
  Hs19Kernel kernel = Hs19Kernel::Exponential;
  double bandwidth = 1.0;             ///< h of the kernel; feature units; > 0 (HS19: 1)
  double neighbourhood_radius = 0.5;  ///< L2 radius of N(x); feature units; > 0
  int max_iterations = 100;           ///< shifts per starting point; >= 1
  double tolerance = 1e-6;            ///< a start has converged when its shift is shorter; feature units; > 0
  double merge_radius = 0.25;         ///< converged points closer than this are one cluster; feature units; > 0
  /// False, naming the option, its value and the bound, when an option is out of range.
  bool is_valid(std::string* why) const;
};

/// Runs HS19 Eq. 4 from every row of `X` (#points x d): m(x) = Σ K(x_i - x) x_i / Σ K(x_i - x)
/// over x_i in N(x), N(x) the points within neighbourhood_radius of x grown to every member of
/// any group of `group` (#points ids, any integers) it touches. Converged points closer than
/// merge_radius share a cluster (transitively, HS19 §4.1.2: "the two clusters are clustered
/// together"), and every group is put in one cluster. Labels are compacted in order of first
/// appearance; modes are the mean end points of each cluster. Deterministic; the starts run on
/// up to `threads` threads. Throws std::invalid_argument for invalid options or when
/// group.size() != X.rows(). An empty X gives an empty result.
COHANDLE_EXPORT MeanShiftResult hs19_mean_shift(const Eigen::MatrixXd& X, const std::vector<int>& group,
                                                const Hs19MeanShiftOptions& options, int threads);

}  // namespace cohandle
