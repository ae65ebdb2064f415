#pragma once
// Constrained mean shift (YK14 §4.2, Eq. 2): Gaussian-kernel mean shift on feature vectors
// whose neighbourhoods grow to whole must-link groups (the seed clusters).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"

namespace cohandle {

struct COHANDLE_EXPORT MeanShiftOptions {
  double bandwidth = 0.01;            ///< h of the kernel K(d) = exp(-c |d|^2), c = 1 / (2 h^2); feature units; > 0
  double neighbourhood_radius = 0.0;  ///< L2 radius of N(x); 0 = 2.5 h; >= 0
  int max_iterations = 100;           ///< shifts per starting point; >= 1
  double tolerance = 1e-6;            ///< a start has converged when its shift is shorter; feature units; > 0
  double merge_radius = 0.0;          ///< converged points closer than this are one mode; 0 = h / 2; >= 0
  /// Find neighbourhoods and mode merges through a k-d tree instead of measuring every pair.
  /// The result is the same either way (false is the check the tests make).
  bool spatial_index = true;
  /// Stop a start's shift once it enters a ball around the end point of its group's first member
  /// in which Eq. 2 provably contracts to one fixed point (docs/clustering.md, "Basins"); its end
  /// point is then that end point, within (0.9 tolerance + |m(e) - e|) / 0.1 of where the full
  /// shift would stop. False shifts every start to its own convergence.
  bool basins = true;
  /// At most this many members of each group start a shift; 0: every point starts (YK14, and
  /// the same result whenever no group has more members than the limit: a group holds about one
  /// surface per model, so collections of up to 100 models get every start by default). The
  /// starts are the group's first member and then, one at a time, the member farthest from the
  /// starts chosen so far (farthest-point sampling in feature space, ties to the lower index);
  /// every other member ends where the start nearest to it ended. A group lands in one cluster
  /// whatever its members' end points, so what can be lost is a join of two groups that only
  /// an unchosen member's shift would have found (docs/clustering.md, "Starts"). Large
  /// collections: the shifts then cost (groups x starts) instead of (points), linear in the
  /// number of models instead of quadratic.
  int starts_per_group = 100;
  /// False, naming the option, its value and the bound, when an option is out of range.
  bool is_valid(std::string* why) const;
};

struct MeanShiftResult {
  std::vector<int> label;       ///< #points cluster id, compacted in order of first appearance
  Eigen::MatrixXd modes;        ///< #clusters x d, mean of the converged points of each cluster
  Eigen::MatrixXd end_points;   ///< #points x d, where the shift started at each point ended
  int cluster_count = 0;
  int max_iterations_used = 0;  ///< largest number of shifts any start needed
  bool converged = true;        ///< every start converged within max_iterations
};

/// Runs Eq. 2 from every row of `X` (#points x d): m(x) = Σ K(x_i - x) x_i / Σ K(x_i - x) over
/// x_i in N(x), where N(x) holds the points within neighbourhood_radius of x and, whenever it
/// holds one member of a group of `group` (#points ids, any integers), every member of that
/// group. Converged points closer than merge_radius share a mode (transitively); then every
/// group is put in one cluster, joining the modes its members reached. Deterministic; the
/// starts run on up to `threads` threads. Throws std::invalid_argument for invalid options or
/// when group.size() != X.rows(). An empty X gives an empty result.
COHANDLE_EXPORT MeanShiftResult constrained_mean_shift(const Eigen::MatrixXd& X, const std::vector<int>& group,
                                                       const MeanShiftOptions& options, int threads);

/// The clusters of mean-shift end points (#points x d): points within `merge_radius` of each
/// other share a mode, transitively; then every must-link group (`group[i]` >= 0 ties points of
/// one id together) joins the modes its members reached. Fills result->label (compact ids in order
/// of first appearance), cluster_count, modes (mean end point per cluster) and end_points. With
/// `spatial_index` the close pairs come from a k-d tree, without it from every pair; the labels
/// are the same.
COHANDLE_EXPORT void label_modes(Eigen::MatrixXd end, double merge_radius, const std::vector<int>& group,
                                 MeanShiftResult* result, bool spatial_index = true);

}  // namespace cohandle
