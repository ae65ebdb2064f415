#pragma once
// fem_stiffness: linear-elastic stiffness of 4-node tetrahedra with YK14's orthotropic material.
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "tet_mesh.h"

namespace cohandle::fem {

/// The material of one tetrahedron (YK14 §5): Young's moduli along x, y, z and one shear modulus,
/// no coupling between the normal strains. D = diag(E_x, E_y, E_z, G, G, G) in Voigt notation
/// (strains e_xx, e_yy, e_zz, g_yz, g_xz, g_xy with engineering shears).
struct TetMaterial {
  Eigen::Vector3d E = Eigen::Vector3d::Ones();
  double G = 0.5;
};

/// YK14's material from directional vulnerabilities: E = v, G = max(E) / 2.
TetMaterial vulnerability_material(const Eigen::Vector3d& v);

/// The 12 x 12 element stiffness vol · B^T D B of tetrahedron t (dofs x0 y0 z0 x1 ...).
/// Precondition: positive volume.
Eigen::Matrix<double, 12, 12> element_stiffness(const MatrixX3d& V, const TetMatrix& T, int t, const TetMaterial& m);

/// The global 3N x 3N stiffness K (vertex v's dofs 3v, 3v + 1, 3v + 2), assembled once per
/// segment. Symmetric positive semi-definite with the six rigid motions in its null space.
Eigen::SparseMatrix<double> assemble_stiffness(const MatrixX3d& V, const TetMatrix& T,
                                               const std::vector<TetMaterial>& materials);

}  // namespace cohandle::fem
