#include "closest_triangle_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace cohandle::segment_internal {

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  // Closest point by Voronoi region of the triangle (vertex, edge or interior regions).
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double denom = d1 - d3;
    const double t = denom > 0.0 ? d1 / denom : 0.0;
    return (p - (a + t * ab)).norm();
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double denom = d2 - d6;
    const double t = denom > 0.0 ? d2 / denom : 0.0;
    return (p - (a + t * ac)).norm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double denom = (d4 - d3) + (d5 - d6);
    const double t = denom > 0.0 ? (d4 - d3) / denom : 0.0;
    return (p - (b + t * (c - b))).norm();
  }
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) {
    // Degenerate (collinear) triangle: the closest of its three edges.
    auto segment = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& e) {
      const Eigen::Vector3d d = e - s;
      const double len2 = d.squaredNorm();
      const double t = len2 > 0.0 ? std::clamp((p - s).dot(d) / len2, 0.0, 1.0) : 0.0;
      return (p - (s + t * d)).norm();
    };
    return std::min({segment(a, b), segment(b, c), segment(c, a)});
  }
  const double v = vb / sum, w = vc / sum;
  return (p - (a + v * ab + w * ac)).norm();
}

ClosestTriangleGrid::ClosestTriangleGrid(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces)
    : V_(V), F_(F) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(0.0), hi = Eigen::Vector3d::Constant(0.0);
  bool first = true;
  for (int f : faces) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = V.row(F(f, k)).transpose();
      if (first) {
        lo = hi = p;
        first = false;
      }
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  const Eigen::Vector3d size = hi - lo;
  const double diag = size.norm();
  // About one triangle per cell on a surface: cells of diag / sqrt(#faces), at most 64 a side.
  cell_ = diag > 0.0 ? diag / std::max(1.0, std::sqrt(static_cast<double>(faces.size()))) : 1.0;
  cell_ = std::max(cell_, diag / 64.0);
  if (!(cell_ > 0.0)) cell_ = 1.0;
  origin_ = lo;
  for (int k = 0; k < 3; ++k) dims_[k] = std::max(1, static_cast<int>(std::ceil(size[k] / cell_)) + (size[k] > 0 ? 0 : 1));
  for (int k = 0; k < 3; ++k) dims_[k] = std::min(dims_[k], 65);
  cells_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2], {});
  auto index = [&](double x, int k) {
    return std::clamp(static_cast<int>(std::floor((x - origin_[k]) / cell_)), 0, dims_[k] - 1);
  };
  for (int f : faces) {
    Eigen::Vector3d flo = V.row(F(f, 0)).transpose(), fhi = flo;
    for (int k = 1; k < 3; ++k) {
      flo = flo.cwiseMin(V.row(F(f, k)).transpose());
      fhi = fhi.cwiseMax(V.row(F(f, k)).transpose());
    }
    for (int x = index(flo.x(), 0); x <= index(fhi.x(), 0); ++x)
      for (int y = index(flo.y(), 1); y <= index(fhi.y(), 1); ++y)
        for (int z = index(flo.z(), 2); z <= index(fhi.z(), 2); ++z)
          cells_[(static_cast<std::size_t>(x) * dims_[1] + y) * dims_[2] + z].push_back(f);
  }
}

ClosestTriangleGrid::Hit ClosestTriangleGrid::closest(const Eigen::Vector3d& p, double max_distance,
                                                      const std::function<bool(int)>& skip) const {
  Hit best{max_distance, -1};
  int c[3];
  // Distance from p to the walls of its cell; 0 when p lies outside the grid.
  double inset = std::numeric_limits<double>::max();
  for (int k = 0; k < 3; ++k) {
    const int raw = static_cast<int>(std::floor((p[k] - origin_[k]) / cell_));
    c[k] = std::clamp(raw, 0, dims_[k] - 1);
    if (raw != c[k]) inset = 0.0;
    const double lo = origin_[k] + c[k] * cell_;
    inset = std::min({inset, p[k] - lo, lo + cell_ - p[k]});
  }
  inset = std::max(inset, 0.0);
  const int max_ring = std::max({dims_[0], dims_[1], dims_[2]});
  for (int r = 0; r <= max_ring; ++r) {
    // Cells of ring r and beyond are at least (r - 1) cells plus p's inset away from p.
    if (r > 0 && (r - 1) * cell_ + inset >= best.distance) break;
    for (int x = c[0] - r; x <= c[0] + r; ++x) {
      if (x < 0 || x >= dims_[0]) continue;
      for (int y = c[1] - r; y <= c[1] + r; ++y) {
        if (y < 0 || y >= dims_[1]) continue;
        for (int z = c[2] - r; z <= c[2] + r; ++z) {
          if (z < 0 || z >= dims_[2]) continue;
          if (std::max({std::abs(x - c[0]), std::abs(y - c[1]), std::abs(z - c[2])}) != r) continue;
          for (int f : cells_[(static_cast<std::size_t>(x) * dims_[1] + y) * dims_[2] + z]) {
            if (skip && skip(f)) continue;
            const double d = point_triangle_distance(p, V_.row(F_(f, 0)).transpose(), V_.row(F_(f, 1)).transpose(),
                                                     V_.row(F_(f, 2)).transpose());
            if (d < best.distance) best = {d, f};
          }
        }
      }
    }
  }
  return best;
}

void sample_surface(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces, int count,
                    std::vector<Eigen::Vector3d>* points, std::vector<int>* point_faces) {
  std::vector<double> cumulative(faces.size() + 1, 0.0);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const int f = faces[i];
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(), c = V.row(F(f, 2)).transpose();
    cumulative[i + 1] = cumulative[i] + 0.5 * (b - a).cross(c - a).norm();
  }
  const double total = cumulative.back();
  if (!(total > 0.0) || count <= 0) return;
  // Stratified positions along the cumulative area pick the faces; an R2 low-discrepancy
  // sequence places each point inside its triangle. No random state: same input, same samples.
  constexpr double kAlpha1 = 0.7548776662466927, kAlpha2 = 0.5698402909980532;
  for (int s = 0; s < count; ++s) {
    const double target = (s + 0.5) / count * total;
    std::size_t i = static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), target) -
                                             cumulative.begin());
    i = std::clamp<std::size_t>(i, 1, faces.size()) - 1;
    const int f = faces[i];
    double u = std::fmod(0.5 + kAlpha1 * (s + 1), 1.0), v = std::fmod(0.5 + kAlpha2 * (s + 1), 1.0);
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(), c = V.row(F(f, 2)).transpose();
    points->push_back(a + u * (b - a) + v * (c - a));
    if (point_faces) point_faces->push_back(f);
  }
}

}  // namespace cohandle::segment_internal
