#include "cohandle/geometry/pca.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace cohandle {

namespace {

// Eigenvectors are defined up to sign; fixing it makes equal inputs give equal frames.
Eigen::Vector3d canonical_sign(const Eigen::Vector3d& v) {
  int largest = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(v[k]) > std::abs(v[largest]) + 1e-12) largest = k;
  }
  return v[largest] < 0.0 ? Eigen::Vector3d(-v) : v;
}

}  // namespace

Pca pca(const MatrixX3d& points, const std::vector<double>& weights) {
  const Eigen::Index n = points.rows();
  if (n == 0) throw std::invalid_argument("pca needs at least one point");
  if (!weights.empty() && static_cast<Eigen::Index>(weights.size()) != n) {
    throw std::invalid_argument("pca got " + std::to_string(weights.size()) + " weights for " + std::to_string(n) +
                                " points");
  }
  double total = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[static_cast<std::size_t>(i)];
    if (!(w >= 0.0) || !std::isfinite(w)) {
      throw std::invalid_argument("pca weight " + std::to_string(i) + " is negative or not finite");
    }
    total += w;
    mean += w * points.row(i).transpose();
  }
  if (!(total > 0.0)) throw std::invalid_argument("pca weights sum to zero");
  mean /= total;

  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[static_cast<std::size_t>(i)];
    Eigen::Vector3d d = points.row(i).transpose() - mean;
    covariance += w * d * d.transpose();
  }
  covariance /= total;

  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  Pca out;
  out.mean = mean;
  // The solver sorts eigenvalues ascending.
  for (int k = 0; k < 3; ++k) out.sigma[k] = std::max(0.0, solver.eigenvalues()[2 - k]);
  Eigen::Vector3d e1 = canonical_sign(solver.eigenvectors().col(2));
  Eigen::Vector3d e2 = canonical_sign(solver.eigenvectors().col(1));
  out.axes.col(0) = e1;
  out.axes.col(1) = e2;
  out.axes.col(2) = e1.cross(e2).normalized();
  return out;
}

}  // namespace cohandle
