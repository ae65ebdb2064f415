#pragma once
// pca: principal components of a (weighted) point set.
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

struct Pca {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  /// Variances along the axes, σ1 >= σ2 >= σ3 >= 0 (the σ of YK14 §4.3, eigenvalues of the
  /// covariance matrix).
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
  /// Columns: the principal axes, in the order of `sigma`. Signs are canonical so that equal
  /// inputs give equal frames: the first two columns have their largest-magnitude component
  /// positive, and the third is their cross product (the frame is a rotation).
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
};

/// PCA of `points` (#P x 3) with optional per-point `weights` (#P, non-negative; empty means
/// all 1). Throws std::invalid_argument when there are no points, the weight count differs
/// from the point count, a weight is negative or not finite, or the weights sum to zero.
COHANDLE_EXPORT Pca pca(const MatrixX3d& points, const std::vector<double>& weights = {});

}  // namespace cohandle
