#include <map>
#include <numeric>
#include <vector>

#include "cohandle/cluster/constrained_mean_shift.h"
#include "cohandle/cluster/clustering_from_labels.h"
#include "feature_index.h"
#include "../core/disjoint_sets.h"

namespace cohandle {

using detail::find_root;

void label_modes(Eigen::MatrixXd end, double merge_radius, const std::vector<int>& group, MeanShiftResult* result,
                 bool spatial_index) {
  const Eigen::Index n = end.rows();
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  // A component's root is its smallest index whatever the order of the joins, so the pairs may
  // come from the index or from the full double loop.
  auto join = [&](Eigen::Index a, Eigen::Index b) {
    if ((end.row(a) - end.row(b)).norm() < merge_radius) {
      const int ra = find_root(parent, static_cast<int>(a)), rb = find_root(parent, static_cast<int>(b));
      if (ra != rb) parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
    }
  };
  if (spatial_index && n > 0) {
    // End points are often equal bit for bit (the basins' centres, the stand-ins of
    // MeanShiftOptions::starts_per_group): the index holds each distinct point once, its first
    // occurrence, and every copy joins that one, so the components are those of all pairs
    // without a query per copy (which would return every copy: quadratic in the copies).
    std::map<std::vector<double>, Eigen::Index> first_of;
    std::vector<Eigen::Index> distinct;
    std::vector<Eigen::Index> first(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      std::vector<double> key(static_cast<std::size_t>(end.cols()));
      for (Eigen::Index k = 0; k < end.cols(); ++k) key[static_cast<std::size_t>(k)] = end(i, k);
      const auto [it, inserted] = first_of.emplace(std::move(key), i);
      if (inserted) distinct.push_back(i);
      first[static_cast<std::size_t>(i)] = it->second;
    }
    Eigen::MatrixXd points(static_cast<Eigen::Index>(distinct.size()), end.cols());
    for (std::size_t k = 0; k < distinct.size(); ++k) points.row(static_cast<Eigen::Index>(k)) = end.row(distinct[k]);
    const cluster_internal::FeatureIndex index(points);
    std::vector<std::pair<unsigned, double>> scratch;
    std::vector<int> candidates;
    for (std::size_t a = 0; a < distinct.size(); ++a) {
      index.candidates(points.row(static_cast<Eigen::Index>(a)).transpose(), merge_radius, &scratch, &candidates);
      for (int b : candidates) {
        if (static_cast<std::size_t>(b) > a) join(distinct[a], distinct[static_cast<std::size_t>(b)]);
      }
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      if (first[static_cast<std::size_t>(i)] != i) join(first[static_cast<std::size_t>(i)], i);
    }
  } else {
    for (Eigen::Index a = 0; a < n; ++a) {
      for (Eigen::Index b = a + 1; b < n; ++b) join(a, b);
    }
  }
  std::vector<int> raw(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) raw[static_cast<std::size_t>(i)] = find_root(parent, static_cast<int>(i));
  // Must-link: a group whose members reached different modes joins them.
  raw = merge_labels_by_group(raw, group);

  std::map<int, int> compact;
  result->label.resize(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    result->label[static_cast<std::size_t>(i)] =
        compact.emplace(raw[static_cast<std::size_t>(i)], static_cast<int>(compact.size())).first->second;
  }
  result->cluster_count = static_cast<int>(compact.size());
  result->modes = Eigen::MatrixXd::Zero(result->cluster_count, end.cols());
  Eigen::VectorXd count = Eigen::VectorXd::Zero(result->cluster_count);
  for (Eigen::Index i = 0; i < n; ++i) {
    result->modes.row(result->label[static_cast<std::size_t>(i)]) += end.row(i);
    count[result->label[static_cast<std::size_t>(i)]] += 1.0;
  }
  for (int k = 0; k < result->cluster_count; ++k) result->modes.row(k) /= count[k];
  result->end_points = std::move(end);
}

}  // namespace cohandle
