#pragma once
// k-means of weighted groups of points: the algorithm behind the kmeans clusterer, free of any
// cohandle type so it can be tested on its own.
//
// Every group (a YK14 seed cluster: surfaces that must end up together) is one point, the mean of
// its members, weighted by its member count. Lloyd's algorithm on these weighted means minimises
// exactly the k-means energy of the members under the constraint that a group is never split,
// since sum_i |x_i - c|^2 = sum_g (w_g |m_g - c|^2 + const_g).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cohandle_kmeans {

/// The kmeans stage's parameters; the plugin's YAML keys are these field names.
struct KMeansOptions {
  int clusters = 20;        ///< k, number of clusters; >= 1, lowered to the group count when larger
  int restarts = 4;         ///< independent k-means++ starts; the lowest energy wins; >= 1
  int max_iterations = 100; ///< Lloyd iterations per start; >= 1
  bool standardize = true;  ///< scale every feature to unit variance over the points first
  std::int64_t seed = 0;    ///< k-means++ stream, mixed with the run's seed; >= 0

  /// False, with the field, its value and the bound in `why`, when a field is out of range.
  bool is_valid(std::string* why) const;
};

struct KMeansResult {
  std::vector<int> group_cluster;  ///< cluster id per group, in [0, cluster_count)
  int cluster_count = 0;           ///< min(options.clusters, #groups)
  double energy = 0.0;             ///< sum over points of the squared distance to their centre
  int iterations = 0;              ///< Lloyd iterations of the winning start
  bool converged = false;          ///< the winning start stopped because no group moved
};

/// Clusters the rows of `points` (#points x d, finite) whose groups are `group` (one id per
/// row, in [0, group_count)) into k-means clusters that never split a group. The result depends
/// only on the inputs, `options` and `run_seed`, not on `threads` (restarts run in parallel, each
/// with its own stream, and ties go to the earliest start). No points gives an empty result.
/// Throws std::invalid_argument when sizes or ids disagree or `options` is not valid.
KMeansResult kmeans_groups(const Eigen::MatrixXd& points, const std::vector<int>& group, int group_count,
                           const KMeansOptions& options, std::uint64_t run_seed, int threads);

}  // namespace cohandle_kmeans
