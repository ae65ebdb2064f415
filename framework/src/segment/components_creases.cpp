#include "cohandle/segment/components_creases.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include <Eigen/Geometry>

#include "closest_triangle_grid.h"
#include "cohandle/segment/weld_vertices.h"

namespace cohandle {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  // The smaller root survives, so that roots do not depend on the order of the unions.
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) parent[b] = a;
    else parent[a] = b;
  }
};

struct EdgeUse {
  int a, b;      // welded vertex ids, a < b
  int face;
  bool forward;  // the face walks a -> b
  int opposite;  // the face's third (original) vertex
};

}  // namespace

bool ComponentsCreasesOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(crease_angle_deg > 0.0 && crease_angle_deg <= 180.0))
    return fail("crease_angle_deg is " + std::to_string(crease_angle_deg) + ", must be in (0, 180]");
  if (crease_edges != "concave" && crease_edges != "all" && crease_edges != "none")
    return fail("crease_edges is '" + crease_edges + "', must be one of concave, all, none");
  if (!(min_segment_area >= 0.0 && min_segment_area < 1.0))
    return fail("min_segment_area is " + std::to_string(min_segment_area) + ", must be in [0, 1)");
  if (!(weld_tolerance >= 0.0 && weld_tolerance <= 0.1))
    return fail("weld_tolerance is " + std::to_string(weld_tolerance) + ", must be in [0, 0.1]");
  return true;
}

ComponentsCreasesResult segment_components_creases(const Mesh& mesh, const ComponentsCreasesOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  const MatrixX3d& V = mesh.V;
  const MatrixX3i& F = mesh.F;
  const int nf = static_cast<int>(F.rows());
  ComponentsCreasesResult result;
  if (nf == 0) return result;

  const double diag = bounding_box_diagonal(V);
  const std::vector<int> rep = weld_vertices(V, options.weld_tolerance * diag);

  std::vector<Eigen::Vector3d> normal(nf);
  std::vector<double> area(nf);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(), c = V.row(F(f, 2)).transpose();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    area[f] = 0.5 * n.norm();
    normal[f] = area[f] > 0.0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
  }

  std::vector<EdgeUse> uses;
  uses.reserve(static_cast<std::size_t>(nf) * 3);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = rep[F(f, k)], b = rep[F(f, (k + 1) % 3)];
      if (a == b) continue;
      uses.push_back({std::min(a, b), std::max(a, b), f, a < b, F(f, (k + 2) % 3)});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return std::tie(x.a, x.b, x.face) < std::tie(y.a, y.b, y.face);
  });

  const double cos_crease = std::cos(options.crease_angle_deg * kPi / 180.0);
  const bool cut_convex = options.crease_edges == "all";
  const bool cut_any = options.crease_edges != "none";
  // Whether the edge between the faces of uses x and y cuts.
  auto is_crease = [&](const EdgeUse& x, const EdgeUse& y) {
    if (!cut_any || area[x.face] <= 0.0 || area[y.face] <= 0.0) return false;
    // Consistently oriented neighbours walk a shared edge in opposite directions; otherwise
    // the normals say nothing about the angle between the surfaces.
    if (x.forward == y.forward) return false;
    if (normal[x.face].dot(normal[y.face]) >= cos_crease) return false;
    if (cut_convex) return true;
    // Concave: the neighbour's far vertex lies in front of this face (outside, normals out).
    const Eigen::Vector3d q = V.row(y.opposite).transpose() - V.row(F(x.face, 0)).transpose();
    const double height = normal[x.face].dot(q);
    return height > 1e-9 * diag;
  };

  UnionFind components(nf), regions(nf);
  // Faces adjacent across an edge, for merging small regions later.
  std::vector<std::pair<int, int>> adjacent;
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].a == uses[i].a && uses[j].b == uses[i].b) ++j;
    // An edge with more than two faces is where separate parts touch (a wheel glued to the
    // body along its rim, as exporters that merge coincident vertices produce): it makes them
    // neighbours for merging small regions, but does not connect them.
    const bool manifold = j - i == 2;
    for (std::size_t p = i; p < j; ++p) {
      for (std::size_t q = p + 1; q < j; ++q) {
        adjacent.emplace_back(uses[p].face, uses[q].face);
        if (!manifold) continue;
        components.unite(uses[p].face, uses[q].face);
        if (is_crease(uses[p], uses[q])) ++result.crease_edge_count;
        else regions.unite(uses[p].face, uses[q].face);
      }
    }
    i = j;
  }
  // A face without area bends nothing; it goes with whatever it touches.
  for (const auto& [f, g] : adjacent) {
    if (area[f] <= 0.0 || area[g] <= 0.0) {
      components.unite(f, g);
      regions.unite(f, g);
    }
  }
  for (int f = 0; f < nf; ++f) {
    if (components.find(f) == f) ++result.component_count;
  }

  // Merge regions below the area threshold, smallest first; a merged region's area grows, so
  // it may stop being small before its turn comes.
  double total_area = 0.0;
  for (double a : area) total_area += a;
  const double min_area = options.min_segment_area * total_area;
  std::vector<double> region_area(nf, 0.0);
  for (int f = 0; f < nf; ++f) region_area[regions.find(f)] += area[f];
  std::vector<int> roots;
  for (int f = 0; f < nf; ++f) {
    if (regions.find(f) == f) roots.push_back(f);
  }
  std::stable_sort(roots.begin(), roots.end(), [&](int x, int y) { return region_area[x] < region_area[y]; });
  std::vector<int> all_faces(nf);
  std::iota(all_faces.begin(), all_faces.end(), 0);
  // Per-face neighbours (compressed rows) and per-region member faces, so that each merge
  // looks only at the faces of the region being merged.
  std::vector<int> neighbour_start(nf + 1, 0), neighbours(2 * adjacent.size());
  for (const auto& [f, g] : adjacent) {
    ++neighbour_start[f + 1];
    ++neighbour_start[g + 1];
  }
  for (int f = 0; f < nf; ++f) neighbour_start[f + 1] += neighbour_start[f];
  {
    std::vector<int> fill(neighbour_start.begin(), neighbour_start.end() - 1);
    for (const auto& [f, g] : adjacent) {
      neighbours[fill[f]++] = g;
      neighbours[fill[g]++] = f;
    }
  }
  std::vector<std::vector<int>> members(nf);
  for (int f = 0; f < nf; ++f) members[regions.find(f)].push_back(f);
  std::unique_ptr<segment_internal::ClosestTriangleGrid> grid;
  int live_regions = static_cast<int>(roots.size());
  for (int root : roots) {
    const int r = regions.find(root);
    if (live_regions <= 1 || region_area[r] >= min_area) continue;
    // Largest neighbour across an edge.
    int target = -1;
    for (int f : members[r]) {
      for (int i = neighbour_start[f]; i < neighbour_start[f + 1]; ++i) {
        const int other = regions.find(neighbours[i]);
        if (other == r) continue;
        if (target < 0 || region_area[other] > region_area[target] ||
            (region_area[other] == region_area[target] && other < target)) {
          target = other;
        }
      }
    }
    if (target < 0) {
      // A separate small part: the region whose surface comes nearest to its vertices.
      if (!grid) grid = std::make_unique<segment_internal::ClosestTriangleGrid>(V, F, all_faces);
      double best = 2.0 * diag + 1.0;
      for (int f : members[r]) {
        for (int k = 0; k < 3; ++k) {
          const auto hit = grid->closest(V.row(F(f, k)).transpose(), best,
                                         [&](int g) { return regions.find(g) == r; });
          if (hit.face >= 0 && hit.distance < best) {
            best = hit.distance;
            target = regions.find(hit.face);
          }
        }
      }
    }
    if (target < 0) continue;
    const double merged = region_area[r] + region_area[target];
    regions.unite(r, target);
    const int kept = regions.find(r), gone = kept == r ? target : r;
    region_area[kept] = merged;
    members[kept].insert(members[kept].end(), members[gone].begin(), members[gone].end());
    members[gone].clear();
    --live_regions;
    ++result.merged_count;
  }

  result.face_segment.assign(nf, -1);
  std::vector<int> id_of_root(nf, -1);
  for (int f = 0; f < nf; ++f) {
    const int r = regions.find(f);
    if (id_of_root[r] < 0) id_of_root[r] = result.segment_count++;
    result.face_segment[f] = id_of_root[r];
  }
  return result;
}

}  // namespace cohandle
