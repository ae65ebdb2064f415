#include "tet_locator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace cohandle::fem {

Eigen::Vector4d tet_barycentric(const MatrixX3d& V, const TetMatrix& T, int t, const Eigen::Vector3d& p) {
  const Eigen::Vector3d a = V.row(T(t, 0)).transpose();
  Eigen::Matrix3d D;
  for (int k = 0; k < 3; ++k) D.col(k) = V.row(T(t, k + 1)).transpose() - a;
  const Eigen::Vector3d l = D.partialPivLu().solve(p - a);
  return Eigen::Vector4d(1.0 - l.sum(), l(0), l(1), l(2));
}

double point_tet_distance(const MatrixX3d& V, const TetMatrix& T, int t, const Eigen::Vector3d& p) {
  if (tet_barycentric(V, T, t, p).minCoeff() >= 0.0) return 0.0;
  static constexpr int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : faces) {
    best = std::min(best, point_triangle_distance(p, V.row(T(t, f[0])).transpose(), V.row(T(t, f[1])).transpose(),
                                                  V.row(T(t, f[2])).transpose()));
  }
  return best;
}

TetLocator::TetLocator(const MatrixX3d& V, const TetMatrix& T) : V_(V), T_(T) {
  const Eigen::Vector3d lo = V.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = V.colwise().maxCoeff().transpose();
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-12);
  // About one tetrahedron per cell.
  const double cells = std::max<double>(1.0, static_cast<double>(T.rows()));
  cell_ = std::max(std::cbrt(extent.prod() / cells), extent.maxCoeff() / 256.0);
  origin_ = lo;
  for (int k = 0; k < 3; ++k) dims_(k) = std::max(1, static_cast<int>(std::ceil(extent(k) / cell_)));
  const std::size_t cell_count = static_cast<std::size_t>(dims_(0)) * dims_(1) * dims_(2);
  std::vector<int> counts(cell_count + 1, 0);
  const auto for_cells = [&](int t, auto&& fn) {
    Eigen::Vector3d tlo = V.row(T(t, 0)).transpose(), thi = tlo;
    for (int k = 1; k < 4; ++k) {
      tlo = tlo.cwiseMin(V.row(T(t, k)).transpose());
      thi = thi.cwiseMax(V.row(T(t, k)).transpose());
    }
    const Eigen::Vector3i a = cell_of(tlo), b = cell_of(thi);
    for (int i = a(0); i <= b(0); ++i)
      for (int j = a(1); j <= b(1); ++j)
        for (int k = a(2); k <= b(2); ++k) fn((static_cast<std::size_t>(i) * dims_(1) + j) * dims_(2) + k);
  };
  for (int t = 0; t < T.rows(); ++t) for_cells(t, [&](std::size_t c) { ++counts[c + 1]; });
  for (std::size_t c = 0; c < cell_count; ++c) counts[c + 1] += counts[c];
  start_ = counts;
  items_.resize(static_cast<std::size_t>(counts.back()));
  std::vector<int> fill(counts.begin(), counts.end() - 1);
  for (int t = 0; t < T.rows(); ++t) for_cells(t, [&](std::size_t c) { items_[static_cast<std::size_t>(fill[c]++)] = t; });
}

Eigen::Vector3i TetLocator::cell_of(const Eigen::Vector3d& p) const {
  Eigen::Vector3i c;
  for (int k = 0; k < 3; ++k) {
    const double x = std::floor((p(k) - origin_(k)) / cell_);
    c(k) = static_cast<int>(std::clamp(x, 0.0, static_cast<double>(dims_(k) - 1)));
  }
  return c;
}

void TetLocator::candidates(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::vector<int>& out) const {
  out.clear();
  const Eigen::Vector3i a = cell_of(lo), b = cell_of(hi);
  for (int i = a(0); i <= b(0); ++i)
    for (int j = a(1); j <= b(1); ++j)
      for (int k = a(2); k <= b(2); ++k) {
        const std::size_t c = (static_cast<std::size_t>(i) * dims_(1) + j) * dims_(2) + k;
        out.insert(out.end(), items_.begin() + start_[c], items_.begin() + start_[c + 1]);
      }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

TetLocator::Hit TetLocator::locate(const Eigen::Vector3d& p, double tolerance) const {
  Hit hit;
  std::vector<int> cand;
  // Inside: the tetrahedron with the largest smallest weight (robust on shared faces).
  candidates(p, p, cand);
  double best_min = -std::numeric_limits<double>::infinity();
  for (int t : cand) {
    const Eigen::Vector4d w = tet_barycentric(V_, T_, t, p);
    if (w.allFinite() && w.minCoeff() > best_min) {
      best_min = w.minCoeff();
      hit.tet = t;
      hit.weights = w;
    }
  }
  if (hit.tet >= 0 && best_min >= -1e-9) return hit;
  hit = Hit{};
  if (!(tolerance > 0.0)) return hit;
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(tolerance);
  candidates(p - r, p + r, cand);
  double best = tolerance;
  for (int t : cand) {
    const double d = point_tet_distance(V_, T_, t, p);
    if (d <= best && (hit.tet < 0 || d < best) && tet_barycentric(V_, T_, t, p).allFinite()) {
      best = d;
      hit.tet = t;
    }
  }
  if (hit.tet >= 0) {
    hit.weights = tet_barycentric(V_, T_, hit.tet, p);
    hit.distance = best;
  }
  return hit;
}

}  // namespace cohandle::fem
