#pragma once
// A k-d tree over the rows of a feature matrix (nanoflann), for the radius queries of mean shift
// and of mode merging. Private to framework/src/cluster.
#include <algorithm>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nanoflann.hpp>

namespace cohandle::cluster_internal {

/// Rows of `points` (#points x d) as nanoflann's dataset; `points` must outlive the index.
class FeatureRows {
 public:
  explicit FeatureRows(const Eigen::MatrixXd& points) : points_(points) {}
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(points_.rows()); }
  double kdtree_get_pt(std::size_t i, std::size_t k) const {
    return points_(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k));
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }

 private:
  const Eigen::MatrixXd& points_;
};

/// Candidates for "within radius r of q": a superset of the rows whose distance to `q` is at most
/// r, as the index computes distances. Callers test each candidate with their own expression, so
/// the index never decides a result; the query radius is widened by a relative 1e-9 so that no
/// row the caller's rounding keeps is missing.
class FeatureIndex {
 public:
  explicit FeatureIndex(const Eigen::MatrixXd& points)
      : rows_(points),
        tree_(static_cast<std::size_t>(points.cols()), rows_, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}

  /// Row indices within `radius` (feature units) of `q` (d values), ascending, or in the tree's
  /// order (the same for the same query) when `ascending` is false.
  void candidates(const Eigen::VectorXd& q, double radius, std::vector<std::pair<unsigned, double>>* scratch,
                  std::vector<int>* out, bool ascending = true) const {
    scratch->clear();
    out->clear();
    const double r2 = radius * radius * (1.0 + 1e-9) + 1e-300;
    tree_.radiusSearch(q.data(), r2, *scratch, nanoflann::SearchParams(32, 0.0f, false));
    out->reserve(scratch->size());
    for (const auto& [index, d2] : *scratch) out->push_back(static_cast<int>(index));
    if (ascending) std::sort(out->begin(), out->end());
  }

 private:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, FeatureRows>, FeatureRows, -1,
                                                   unsigned>;
  FeatureRows rows_;
  Tree tree_;
};

}  // namespace cohandle::cluster_internal
