#include "cohandle/cluster/hs19_surface_feature.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "cohandle/cluster/angle_defect_curvature.h"
#include "cohandle/cluster/curvature_histogram.h"

namespace cohandle {

namespace {

constexpr double kDegenerate = 0.05;  // relative eigenvalue gap below which axes are arbitrary

Eigen::Vector3d sign_fixed(Eigen::Vector3d v) {
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  return v[k] < 0.0 ? Eigen::Vector3d(-v) : v;
}

// Unit vector of the plane with unit normal `normal` closest to a world axis (the axis least
// aligned with the normal; the lowest index on ties).
Eigen::Vector3d world_axis_in_plane(const Eigen::Vector3d& normal) {
  Eigen::Index k = 0;
  normal.cwiseAbs().minCoeff(&k);
  Eigen::Vector3d a = Eigen::Vector3d::Unit(k);
  return (a - a.dot(normal) * normal).normalized();
}

// Covariance (3 x 3) of the uniform distribution on the surface: exact moments of its triangles,
// or of its samples when it has no faces.
Eigen::Matrix3d area_covariance(const Mesh& volume, const Surface& s) {
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  double total = 0.0;
  if (!s.faces.empty()) {
    for (int f : s.faces) {
      if (f < 0 || f >= volume.F.rows()) throw std::invalid_argument("hs19_surface_feature: face index outside the volume");
      const Eigen::Vector3d a = volume.V.row(volume.F(f, 0)).transpose(), b = volume.V.row(volume.F(f, 1)).transpose(),
                            c = volume.V.row(volume.F(f, 2)).transpose();
      const double A = 0.5 * (b - a).cross(c - a).norm();
      const Eigen::Vector3d sum = a + b + c;
      // ∫ x x^T dA over a triangle = A / 12 (a a^T + b b^T + c c^T + s s^T), s = a + b + c.
      second += A / 12.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
      first += A / 3.0 * sum;
      total += A;
    }
  }
  if (!(total > 0.0)) {
    if (s.samples.rows() == 0) throw std::invalid_argument("hs19_surface_feature: surface '" + s.name + "' has no area and no samples");
    second.setZero();
    first.setZero();
    for (Eigen::Index i = 0; i < s.samples.rows(); ++i) {
      const Eigen::Vector3d p = s.samples.row(i).transpose();
      second += p * p.transpose();
      first += p;
    }
    total = static_cast<double>(s.samples.rows());
  }
  const Eigen::Vector3d mean = first / total;
  return second / total - mean * mean.transpose();
}

// e1 e2 e3 as columns.
Eigen::Matrix3d principal_axes(const Eigen::Matrix3d& covariance) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  const Eigen::Vector3d l(std::max(solver.eigenvalues()[2], 0.0), std::max(solver.eigenvalues()[1], 0.0),
                          std::max(solver.eigenvalues()[0], 0.0));
  Eigen::Matrix3d e;
  e.col(0) = solver.eigenvectors().col(2);
  e.col(1) = solver.eigenvectors().col(1);
  e.col(2) = solver.eigenvectors().col(0);
  const bool top_equal = l[0] - l[1] <= kDegenerate * l[0];
  const bool bottom_equal = l[1] - l[2] <= kDegenerate * l[1];
  if (!(l[0] > 0.0) || (top_equal && bottom_equal)) return Eigen::Matrix3d::Identity();
  if (top_equal) {
    const Eigen::Vector3d n = sign_fixed(e.col(2));
    const Eigen::Vector3d a = world_axis_in_plane(n);
    e.col(0) = sign_fixed(a);
    e.col(1) = sign_fixed(n.cross(a));
    e.col(2) = n;
  } else if (bottom_equal) {
    const Eigen::Vector3d n = sign_fixed(e.col(0));
    const Eigen::Vector3d a = world_axis_in_plane(n);
    e.col(0) = n;
    e.col(1) = sign_fixed(a);
    e.col(2) = sign_fixed(n.cross(a));
  } else {
    for (int k = 0; k < 3; ++k) e.col(k) = sign_fixed(e.col(k));
  }
  return e;
}

}  // namespace

Eigen::VectorXd hs19_surface_feature(const Mesh& volume, const Surface& s, int bins) {
  if (bins < 3) throw std::invalid_argument("hs19_surface_feature: bins = " + std::to_string(bins) + " must be >= 3");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(15);
  const Eigen::Matrix3d e = principal_axes(area_covariance(volume, s));
  for (int k = 0; k < 3; ++k) x.segment<3>(3 * k) = e.col(k);
  x.segment<3>(9) = s.normal;
  if (!s.faces.empty()) {
    const AngleDefectCurvature K = angle_defect_curvature(volume.V, volume.F, s.faces);
    x.segment<3>(12) = curvature_histogram(normalize_curvature(K.curvature), bins, 3).top_means;
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) x[i] = 0.0;  // a non-finite normal from upstream must not poison the clustering
  }
  return x;
}

}  // namespace cohandle
