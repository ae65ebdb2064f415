#pragma once
// PCA of a point set, shared by the learn steps.
#include <algorithm>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "cohandle/model/mesh.h"

namespace cohandle::detail {

struct PointPca {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  ///< λ1 >= λ2 >= λ3 >= 0 (population covariance)
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();     ///< columns e1, e2, e3
  int count = 0;
};

inline void decompose(const Eigen::Matrix3d& C, PointPca& pca) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(C);
  // The solver sorts ascending; we want e1 the largest.
  for (int k = 0; k < 3; ++k) {
    pca.eigenvalues(k) = std::max(0.0, solver.eigenvalues()(2 - k));
    pca.axes.col(k) = solver.eigenvectors().col(2 - k);
  }
  if (pca.axes.determinant() < 0) pca.axes.col(2) = -pca.axes.col(2);
}

inline PointPca point_pca(const MatrixX3d& P) {
  PointPca pca;
  pca.count = static_cast<int>(P.rows());
  if (P.rows() == 0) return pca;
  pca.mean = P.colwise().mean().transpose();
  const Eigen::MatrixXd D = P.rowwise() - pca.mean.transpose();
  decompose((D.transpose() * D) / static_cast<double>(P.rows()), pca);
  return pca;
}

/// PCA of the area measure of triangles `faces` of `mesh` (exact second moments, no sampling):
/// ∫_T x xᵀ dA = A/12 (s sᵀ + a aᵀ + b bᵀ + c cᵀ) with s = a + b + c. `count` is the number of
/// faces; a zero total area gives count 0.
inline PointPca triangle_pca(const Mesh& mesh, const std::vector<int>& faces) {
  PointPca pca;
  double area = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int f : faces) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose(), b = mesh.V.row(mesh.F(f, 1)).transpose(),
                          c = mesh.V.row(mesh.F(f, 2)).transpose();
    const double A = 0.5 * (b - a).cross(c - a).norm();
    const Eigen::Vector3d s = a + b + c;
    area += A;
    first += A * s / 3.0;
    second += A / 12.0 * (s * s.transpose() + a * a.transpose() + b * b.transpose() + c * c.transpose());
  }
  if (!(area > 0)) return pca;
  pca.count = static_cast<int>(faces.size());
  pca.mean = first / area;
  decompose(second / area - pca.mean * pca.mean.transpose(), pca);
  return pca;
}

}  // namespace cohandle::detail
