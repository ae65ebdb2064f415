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

// Median splits along the longest axis of the triangle centres, down to leaves of a few
// triangles.
void build_hierarchy(SurfaceTriangles& t) {
  constexpr int kLeafSize = 4;
  const int count = static_cast<int>(t.a.size());
  t.order.resize(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) t.order[static_cast<std::size_t>(i)] = i;
  t.nodes.clear();
  if (count == 0) return;
  std::vector<Eigen::Vector3d> centre(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    centre[k] = (t.a[k] + t.b[k] + t.c[k]) / 3.0;
  }
  struct Task {
    int node, begin, end;
  };
  t.nodes.push_back(TriangleNode());
  std::vector<Task> tasks = {{0, 0, count}};
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    Eigen::AlignedBox3d box, centres;
    for (int i = task.begin; i < task.end; ++i) {
      const auto k = static_cast<std::size_t>(t.order[static_cast<std::size_t>(i)]);
      box.extend(t.a[k]).extend(t.b[k]).extend(t.c[k]);
      centres.extend(centre[k]);
    }
    t.nodes[static_cast<std::size_t>(task.node)].box = box;
    t.nodes[static_cast<std::size_t>(task.node)].begin = task.begin;
    t.nodes[static_cast<std::size_t>(task.node)].end = task.end;
    if (task.end - task.begin <= kLeafSize) continue;
    Eigen::Index axis = 0;
    centres.sizes().maxCoeff(&axis);
    const int mid = (task.begin + task.end) / 2;
    std::nth_element(t.order.begin() + task.begin, t.order.begin() + mid, t.order.begin() + task.end, [&](int x, int y) {
      const double cx = centre[static_cast<std::size_t>(x)][axis], cy = centre[static_cast<std::size_t>(y)][axis];
      return cx < cy || (cx == cy && x < y);
    });
    const int left = static_cast<int>(t.nodes.size());
    t.nodes.push_back(TriangleNode());
    t.nodes.push_back(TriangleNode());
    t.nodes[static_cast<std::size_t>(task.node)].left = left;
    t.nodes[static_cast<std::size_t>(task.node)].right = left + 1;
    tasks.push_back({left, task.begin, mid});
    tasks.push_back({left + 1, mid, task.end});
  }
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
    const double area = 0.5 * (corner[1] - corner[0]).cross(corner[2] - corner[0]).norm();
    t.area.push_back(area);
    t.total_area += area;
  }
  build_hierarchy(t);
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
  double best2 = std::numeric_limits<double>::infinity();
  if (triangles.nodes.empty()) return best2;
  // Branch and bound: a box farther than the best distance so far cannot hold a closer point;
  // the nearer child is searched first so that the bound tightens early.
  // The stack lives on the call's frame (this runs for every sample of every pair of seed
  // surfaces); a hierarchy deeper than it holds spills into a vector.
  constexpr std::size_t kInline = 64;
  int inline_stack[kInline];
  std::size_t top = 0;
  std::vector<int> spill;
  auto push = [&](int node) {
    if (top < kInline) {
      inline_stack[top++] = node;
    } else {
      spill.push_back(node);
    }
  };
  auto pop = [&]() {
    if (!spill.empty()) {
      const int node = spill.back();
      spill.pop_back();
      return node;
    }
    return inline_stack[--top];
  };
  push(0);
  while (top > 0 || !spill.empty()) {
    const TriangleNode& node = triangles.nodes[static_cast<std::size_t>(pop())];
    if (node.box.squaredExteriorDistance(p) >= best2) continue;
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i) {
        const auto k = static_cast<std::size_t>(triangles.order[static_cast<std::size_t>(i)]);
        best2 = std::min(best2, (p - closest_point_on_triangle(p, triangles.a[k], triangles.b[k], triangles.c[k])).squaredNorm());
      }
      continue;
    }
    const TriangleNode& l = triangles.nodes[static_cast<std::size_t>(node.left)];
    const TriangleNode& r = triangles.nodes[static_cast<std::size_t>(node.right)];
    const bool left_first = l.box.squaredExteriorDistance(p) <= r.box.squaredExteriorDistance(p);
    push(left_first ? node.right : node.left);
    push(left_first ? node.left : node.right);
  }
  return std::sqrt(best2);
}

std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace cohandle::learn_internal
