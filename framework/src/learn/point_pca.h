#pragma once
// PCA of a point set, shared by the learn steps.
#include <algorithm>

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

inline PointPca point_pca(const MatrixX3d& P) {
  PointPca pca;
  pca.count = static_cast<int>(P.rows());
  if (P.rows() == 0) return pca;
  pca.mean = P.colwise().mean().transpose();
  const Eigen::MatrixXd D = P.rowwise() - pca.mean.transpose();
  const Eigen::Matrix3d C = (D.transpose() * D) / static_cast<double>(P.rows());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(C);
  // The solver sorts ascending; we want e1 the largest.
  for (int k = 0; k < 3; ++k) {
    pca.eigenvalues(k) = std::max(0.0, solver.eigenvalues()(2 - k));
    pca.axes.col(k) = solver.eigenvectors().col(2 - k);
  }
  if (pca.axes.determinant() < 0) pca.axes.col(2) = -pca.axes.col(2);
  return pca;
}

}  // namespace cohandle::detail
