// YK14 §4.4: the contact graph of handles.
#include "cohandle/learn/contact_graph.h"

#include <algorithm>
#include <array>
#include <map>
#include <tuple>

#include <Eigen/Geometry>

#include "cohandle/core/parallel.h"

namespace cohandle {
namespace {

using Vec3 = Eigen::Vector3d;

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection §5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = va + vb + vc;
  if (!(denom > 0)) return a;  // degenerate triangle: its first corner stands in for it
  return a + ab * (vb / denom) + ac * (vc / denom);
}

struct SurfaceGeometry {
  std::vector<Vec3> points;                   // face vertices and samples
  std::vector<std::array<Vec3, 3>> triangles;
  std::vector<Eigen::AlignedBox3d> triangle_boxes;
  Eigen::AlignedBox3d box;
};

SurfaceGeometry geometry(const Mesh& volume, const Surface& s) {
  SurfaceGeometry g;
  for (int f : s.faces) {
    std::array<Vec3, 3> t;
    Eigen::AlignedBox3d tb;
    for (int k = 0; k < 3; ++k) {
      t[k] = volume.V.row(volume.F(f, k)).transpose();
      g.points.push_back(t[k]);
      g.box.extend(t[k]);
      tb.extend(t[k]);
    }
    g.triangles.push_back(t);
    g.triangle_boxes.push_back(tb);
  }
  for (Eigen::Index i = 0; i < s.samples.rows(); ++i) {
    g.points.emplace_back(s.samples.row(i).transpose());
    g.box.extend(g.points.back());
  }
  return g;
}

bool within(const SurfaceGeometry& from, const SurfaceGeometry& to, double distance) {
  const double d2 = distance * distance;
  if (to.triangles.empty()) {
    for (const Vec3& p : from.points) {
      for (const Vec3& q : to.points) {
        if ((p - q).squaredNorm() <= d2) return true;
      }
    }
    return false;
  }
  for (const Vec3& p : from.points) {
    if (to.box.exteriorDistance(p) > distance) continue;
    for (std::size_t k = 0; k < to.triangles.size(); ++k) {
      if (to.triangle_boxes[k].exteriorDistance(p) > distance) continue;  // cheap rejection first
      const auto& t = to.triangles[k];
      if ((closest_on_triangle(p, t[0], t[1], t[2]) - p).squaredNorm() <= d2) return true;
    }
  }
  return false;
}

bool touch(const SurfaceGeometry& a, const SurfaceGeometry& b, double distance) {
  if (a.box.isEmpty() || b.box.isEmpty() || a.box.exteriorDistance(b.box) > distance) return false;
  return within(a, b, distance) || within(b, a, distance);
}

}  // namespace

bool surfaces_touch(const Mesh& va, const Surface& a, const Mesh& vb, const Surface& b, double distance) {
  return touch(geometry(va, a), geometry(vb, b), distance);
}

std::vector<ContactEdge> contact_graph(const std::vector<Abstraction>& abstractions, const std::vector<Handle>& handles,
                                       double distance, int threads) {
  struct Placed {
    int segment, surface, handle;
  };
  std::vector<std::vector<Placed>> per_model(abstractions.size());
  for (std::size_t h = 0; h < handles.size(); ++h) {
    for (const HandleInstance& inst : handles[h].instances) {
      per_model.at(static_cast<std::size_t>(inst.shape)).push_back({inst.segment, inst.surface, static_cast<int>(h)});
    }
  }
  // Per model: (a, b) -> touches within one segment.
  std::vector<std::map<std::pair<int, int>, bool>> found(abstractions.size());
  parallel_for(abstractions.size(), threads, [&](std::size_t m) {
    const std::vector<Placed>& placed = per_model[m];
    std::vector<SurfaceGeometry> geo;
    geo.reserve(placed.size());
    for (const Placed& p : placed) {
      const SegmentAbstraction& seg = abstractions[m].segments[static_cast<std::size_t>(p.segment)];
      geo.push_back(geometry(seg.volume, seg.surfaces[static_cast<std::size_t>(p.surface)]));
    }
    for (std::size_t x = 0; x < placed.size(); ++x) {
      for (std::size_t y = x + 1; y < placed.size(); ++y) {
        if (placed[x].handle == placed[y].handle || !touch(geo[x], geo[y], distance)) continue;
        const auto key = std::minmax(placed[x].handle, placed[y].handle);
        found[m][key] = found[m][key] || placed[x].segment == placed[y].segment;
      }
    }
  });
  std::map<std::pair<int, int>, ContactEdge> edges;
  for (const auto& model : found) {
    for (const auto& [key, same] : model) {
      ContactEdge& e = edges[key];
      e.a = key.first;
      e.b = key.second;
      ++e.count;
      e.same_segment = e.same_segment || same;
    }
  }
  std::vector<ContactEdge> out;
  for (const auto& [key, e] : edges) out.push_back(e);
  return out;
}

}  // namespace cohandle
