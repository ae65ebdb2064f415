#include "fem_stiffness.h"

#include <Eigen/Dense>

namespace cohandle::fem {

TetMaterial vulnerability_material(const Eigen::Vector3d& v) {
  TetMaterial m;
  m.E = v;
  m.G = v.maxCoeff() / 2.0;
  return m;
}

Eigen::Matrix<double, 12, 12> element_stiffness(const MatrixX3d& V, const TetMatrix& T, int t, const TetMaterial& m) {
  const Eigen::Vector3d x0 = V.row(T(t, 0)).transpose();
  Eigen::Matrix3d Dm;
  for (int k = 0; k < 3; ++k) Dm.col(k) = V.row(T(t, k + 1)).transpose() - x0;
  const double volume = Dm.determinant() / 6.0;
  // Rows of Dm^-1 are the gradients of the shape functions N1..N3; N0 = 1 - N1 - N2 - N3.
  const Eigen::Matrix3d inv = Dm.inverse();
  Eigen::Matrix<double, 4, 3> grad;
  grad.row(1) = inv.row(0);
  grad.row(2) = inv.row(1);
  grad.row(3) = inv.row(2);
  grad.row(0) = -(grad.row(1) + grad.row(2) + grad.row(3));
  Eigen::Matrix<double, 6, 12> B = Eigen::Matrix<double, 6, 12>::Zero();
  for (int a = 0; a < 4; ++a) {
    const double gx = grad(a, 0), gy = grad(a, 1), gz = grad(a, 2);
    const int c = 3 * a;
    B(0, c) = gx;
    B(1, c + 1) = gy;
    B(2, c + 2) = gz;
    B(3, c + 1) = gz;
    B(3, c + 2) = gy;
    B(4, c) = gz;
    B(4, c + 2) = gx;
    B(5, c) = gy;
    B(5, c + 1) = gx;
  }
  Eigen::Matrix<double, 6, 1> d;
  d << m.E(0), m.E(1), m.E(2), m.G, m.G, m.G;
  return volume * B.transpose() * d.asDiagonal() * B;
}

Eigen::SparseMatrix<double> assemble_stiffness(const MatrixX3d& V, const TetMatrix& T,
                                               const std::vector<TetMaterial>& materials) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(T.rows()) * 144);
  for (int t = 0; t < T.rows(); ++t) {
    const Eigen::Matrix<double, 12, 12> Ke = element_stiffness(V, T, t, materials[static_cast<std::size_t>(t)]);
    for (int a = 0; a < 4; ++a)
      for (int i = 0; i < 3; ++i)
        for (int b = 0; b < 4; ++b)
          for (int j = 0; j < 3; ++j) triplets.emplace_back(3 * T(t, a) + i, 3 * T(t, b) + j, Ke(3 * a + i, 3 * b + j));
  }
  const Eigen::Index n = 3 * V.rows();
  Eigen::SparseMatrix<double> K(n, n);
  K.setFromTriplets(triplets.begin(), triplets.end());
  return K;
}

}  // namespace cohandle::fem
