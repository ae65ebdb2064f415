#include "surface_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>

namespace cohandle::learn_internal {

namespace {

double uniform01(std::mt19937_64& engine) { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }

// Closest point of triangle abc to p, by the Voronoi regions of its vertices, edges and face.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double denom = d1 - d3;
    return denom > 0.0 ? Eigen::Vector3d(a + (d1 / denom) * ab) : a;
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double denom = d2 - d6;
    return denom > 0.0 ? Eigen::Vector3d(a + (d2 / denom) * ac) : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double denom = (d4 - d3) + (d5 - d6);
    return denom > 0.0 ? Eigen::Vector3d(b + ((d4 - d3) / denom) * (c - b)) : b;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) return a;  // degenerate (zero-area) triangle
  const double v = vb / sum, w = vc / sum;
  return a + v * ab + w * ac;
}

}  // namespace

SurfaceTriangles surface_triangles(const SegmentAbstraction& segment, const Surface& surface,
                                   const Eigen::Vector3d& offset, const Eigen::Vector3d& scale) {
  SurfaceTriangles t;
  const Mesh& volume = segment.volume;
  const int vertex_count = static_cast<int>(volume.V.rows());
  for (int f : surface.faces) {
    if (f < 0 || f >= volume.F.rows()) continue;
    Eigen::Vector3d corner[3];
    bool valid = true;
    for (int k = 0; k < 3; ++k) {
      const int v = volume.F(f, k);
      if (v < 0 || v >= vertex_count) { valid = false; break; }
      corner[k] = (volume.V.row(v).transpose() - offset).cwiseQuotient(scale);
    }
    if (!valid) continue;
    t.a.push_back(corner[0]);
    t.b.push_back(corner[1]);
    t.c.push_back(corner[2]);
    const Eigen::Vector3d centre = (corner[0] + corner[1] + corner[2]) / 3.0;
    t.centre.push_back(centre);
    t.radius.push_back(std::max({(corner[0] - centre).norm(), (corner[1] - centre).norm(), (corner[2] - centre).norm()}));
    const double area = 0.5 * (corner[1] - corner[0]).cross(corner[2] - corner[0]).norm();
    t.area.push_back(area);
    t.total_area += area;
  }
  return t;
}

std::vector<Eigen::Vector3d> sample_triangles(const SurfaceTriangles& triangles, int count, std::uint64_t stream_seed) {
  std::vector<Eigen::Vector3d> points;
  if (!(triangles.total_area > 0.0) || count <= 0) return points;
  std::vector<double> cumulative(triangles.area.size());
  double running = 0.0;
  for (std::size_t i = 0; i < triangles.area.size(); ++i) {
    running += triangles.area[i];
    cumulative[i] = running;
  }
  std::mt19937_64 engine(mix_seed(stream_seed));
  points.reserve(static_cast<std::size_t>(count));
  for (int s = 0; s < count; ++s) {
    const double pick = uniform01(engine) * running;
    std::size_t i = static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
    if (i >= cumulative.size()) i = cumulative.size() - 1;
    // Uniform barycentric coordinates by the square-root map of a unit square onto the triangle.
    const double r1 = std::sqrt(uniform01(engine)), r2 = uniform01(engine);
    points.push_back((1.0 - r1) * triangles.a[i] + r1 * (1.0 - r2) * triangles.b[i] + r1 * r2 * triangles.c[i]);
  }
  return points;
}

double distance_to_triangles(const Eigen::Vector3d& p, const SurfaceTriangles& triangles) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < triangles.a.size(); ++i) {
    // A triangle whose bounding sphere is farther than the best so far cannot be closer.
    if ((p - triangles.centre[i]).norm() - triangles.radius[i] >= best) continue;
    const double d = (p - closest_point_on_triangle(p, triangles.a[i], triangles.b[i], triangles.c[i])).norm();
    best = std::min(best, d);
  }
  return best;
}

std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace cohandle::learn_internal
