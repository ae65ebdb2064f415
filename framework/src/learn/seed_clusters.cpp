// Seed clusters of YK14 §4.2: surfaces of equivalent segments joined across shapes by the
// Eq. 1 distance after a bounding-box alignment.
#include "cohandle/core/format_number.h"
#include "cohandle/learn/seed_clusters.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>
#include <utility>

#include <nanoflann.hpp>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "surface_geometry.h"

namespace cohandle {

namespace {

using learn_internal::SurfaceTriangles;

// One surface in its abstraction's unit-cube frame.
struct AlignedSurface {
  SurfaceTriangles triangles;          // empty when the surface lists no usable faces
  std::vector<Eigen::Vector3d> points;  // uniform samples, or the surface's own samples
  double area = 0.0;
  Eigen::AlignedBox3d box;  // holds the points and the triangles' corners (empty when neither)
};

// The box around what Eq. 1 measures of a surface: its points and, when it has them, its triangles.
Eigen::AlignedBox3d surface_box(const AlignedSurface& s) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : s.points) box.extend(p);
  for (std::size_t k = 0; k < s.triangles.a.size(); ++k) {
    box.extend(s.triangles.a[k]);
    box.extend(s.triangles.b[k]);
    box.extend(s.triangles.c[k]);
  }
  return box;
}

// The bounding box of an abstraction's volume, or of its surfaces' samples when the volume is
// empty; lo > hi when there is neither.
void segment_bounds(const SegmentAbstraction& segment, Eigen::Vector3d* lo_out, Eigen::Vector3d* hi_out) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (Eigen::Index v = 0; v < segment.volume.V.rows(); ++v) {
    lo = lo.cwiseMin(segment.volume.V.row(v).transpose());
    hi = hi.cwiseMax(segment.volume.V.row(v).transpose());
  }
  if (segment.volume.V.rows() == 0) {
    for (const Surface& s : segment.surfaces) {
      for (Eigen::Index v = 0; v < s.samples.rows(); ++v) {
        lo = lo.cwiseMin(s.samples.row(v).transpose());
        hi = hi.cwiseMax(s.samples.row(v).transpose());
      }
    }
  }
  *lo_out = lo;
  *hi_out = hi;
}

// segment_bounds as the offset and per-axis scale that map the box onto the unit cube. A flat
// axis keeps scale 1 so that a planar abstraction is translated along it but not blown up.
void unit_cube_map(const SegmentAbstraction& segment, Eigen::Vector3d* offset, Eigen::Vector3d* scale) {
  Eigen::Vector3d lo, hi;
  segment_bounds(segment, &lo, &hi);
  if (!(lo.array() <= hi.array()).all()) {
    *offset = Eigen::Vector3d::Zero();
    *scale = Eigen::Vector3d::Ones();
    return;
  }
  *offset = lo;
  *scale = hi - lo;
  for (int k = 0; k < 3; ++k) {
    if (!((*scale)[k] > 1e-12)) (*scale)[k] = 1.0;
  }
}

std::uint64_t surface_stream(const SurfaceRef& r) {
  using learn_internal::mix_seed;
  return mix_seed(mix_seed(mix_seed(static_cast<std::uint64_t>(r.shape)) ^ static_cast<std::uint64_t>(r.segment)) ^
                  static_cast<std::uint64_t>(r.surface));
}

AlignedSurface align_surface(const SegmentAbstraction& segment, const Surface& surface, const SurfaceRef& ref,
                             const SeedOptions& options) {
  Eigen::Vector3d offset, scale;
  unit_cube_map(segment, &offset, &scale);
  AlignedSurface out;
  out.triangles = learn_internal::surface_triangles(segment, surface, offset, scale);
  if (out.triangles.total_area > 0.0) {
    out.points = learn_internal::sample_triangles(out.triangles, options.samples_per_surface, surface_stream(ref));
    out.area = out.triangles.total_area;
    return out;
  }
  // A surface without faces is represented by its own samples; its area scales by the mean
  // squared axis scale, an isotropic approximation of the anisotropic map.
  out.triangles = SurfaceTriangles();
  for (Eigen::Index v = 0; v < surface.samples.rows(); ++v) {
    out.points.push_back((surface.samples.row(v).transpose() - offset).cwiseQuotient(scale));
  }
  const double mean_square = (scale.array().square().inverse().sum()) / 3.0;
  out.area = surface.area * mean_square;
  return out;
}

double distance_to_surface(const Eigen::Vector3d& p, const AlignedSurface& s) {
  if (!s.triangles.a.empty()) return learn_internal::distance_to_triangles(p, s.triangles);
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& q : s.points) best = std::min(best, (p - q).norm());
  return best;
}

// YK14 Eq. 1: the mean closest-point distance from I to J plus that from J to I.
double eq1_full(const AlignedSurface& I, const AlignedSurface& J) {
  double from_i = 0.0, from_j = 0.0;
  for (const Eigen::Vector3d& p : I.points) from_i += distance_to_surface(p, J);
  for (const Eigen::Vector3d& p : J.points) from_j += distance_to_surface(p, I);
  return from_i / static_cast<double>(I.points.size()) + from_j / static_cast<double>(J.points.size());
}

// Each point's distance to the other surface's box: no closer than that to the surface itself.
// suffix[k] is the sum over points k.. (suffix[size] = 0).
void box_bounds(const AlignedSurface& from, const Eigen::AlignedBox3d& box, std::vector<double>* suffix) {
  suffix->assign(from.points.size() + 1, 0.0);
  for (std::size_t k = from.points.size(); k-- > 0;) {
    (*suffix)[k] = (*suffix)[k + 1] + std::sqrt(box.squaredExteriorDistance(from.points[k]));
  }
}

// Eq. 1 for a pair that may join only when D_IJ <= give_up: infinity as soon as a lower bound of
// D_IJ passes give_up (the distances to the boxes for the points not yet measured), else the
// value eq1_full computes, added in the same order.
double eq1_distance(const AlignedSurface& I, const AlignedSurface& J, double give_up) {
  if (I.points.empty() || J.points.empty()) return std::numeric_limits<double>::infinity();
  if (!std::isfinite(give_up)) return eq1_full(I, J);
  const double ni = static_cast<double>(I.points.size()), nj = static_cast<double>(J.points.size());
  thread_local std::vector<double> bound_i, bound_j;
  box_bounds(I, J.box, &bound_i);
  box_bounds(J, I.box, &bound_j);
  if (bound_i[0] / ni + bound_j[0] / nj > give_up) return std::numeric_limits<double>::infinity();
  double from_i = 0.0, from_j = 0.0;
  for (std::size_t k = 0; k < I.points.size(); ++k) {
    from_i += distance_to_surface(I.points[k], J);
    if ((from_i + bound_i[k + 1]) / ni + bound_j[0] / nj > give_up) return std::numeric_limits<double>::infinity();
  }
  const double mean_i = from_i / ni;
  for (std::size_t k = 0; k < J.points.size(); ++k) {
    from_j += distance_to_surface(J.points[k], I);
    if (mean_i + (from_j + bound_j[k + 1]) / nj > give_up) return std::numeric_limits<double>::infinity();
  }
  return mean_i + from_j / nj;
}

// A pair whose Eq. 1 lower bound exceeds its threshold by this relative margin (plus an absolute
// one far above the rounding of the sums) is certainly not joined; the bounds give up only beyond it.
constexpr double kBoundMargin = 1e-9;
constexpr double kBoundSlack = 1e-10;

// The dimensions of an abstraction's segment box in the normalised frame (zero when it has no
// box): the descriptor by which SeedPartners::Nearest picks the abstractions to compare.
Eigen::Vector3d segment_dimensions(const SegmentAbstraction& segment) {
  Eigen::Vector3d lo, hi;
  segment_bounds(segment, &lo, &hi);
  if (!(lo.array() <= hi.array()).all()) return Eigen::Vector3d::Zero();
  return hi - lo;
}

// Points of R^3 as nanoflann's dataset.
class DescriptorRows {
 public:
  explicit DescriptorRows(const std::vector<Eigen::Vector3d>& points) : points_(points) {}
  std::size_t kdtree_get_point_count() const { return points_.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t k) const { return points_[i][static_cast<Eigen::Index>(k)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }

 private:
  const std::vector<Eigen::Vector3d>& points_;
};

// For abstractions 0..m-1 of one segment name with descriptors `d`: per abstraction a, the
// partners b > a (ascending) it is compared with, where a and b are partners when either is
// among the `count` nearest of the other by descriptor distance (from a k-d tree; which of
// several equally near abstractions is taken is fixed by the tree, so it does not depend on the
// thread count).
std::vector<std::vector<int>> nearest_partners(const std::vector<Eigen::Vector3d>& d, int count, int threads) {
  const std::size_t m = d.size();
  std::vector<std::vector<int>> nearest(m);
  DescriptorRows rows(d);
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, DescriptorRows>, DescriptorRows,
                                                   3, unsigned>;
  Tree tree(3, rows, nanoflann::KDTreeSingleIndexAdaptorParams(8));
  const std::size_t want = std::min(m, static_cast<std::size_t>(count) + 1);  // + itself
  parallel_for(m, threads, [&](std::size_t a) {
    std::vector<unsigned> index(want);
    std::vector<double> d2(want);
    const std::size_t found = tree.knnSearch(d[a].data(), want, index.data(), d2.data());
    for (std::size_t k = 0; k < found && nearest[a].size() < static_cast<std::size_t>(count); ++k) {
      if (index[k] != a) nearest[a].push_back(static_cast<int>(index[k]));
    }
  });
  std::vector<std::vector<int>> later(m);
  for (std::size_t a = 0; a < m; ++a) {
    for (int b : nearest[a]) {
      const auto lo = std::min(static_cast<int>(a), b), hi = std::max(static_cast<int>(a), b);
      later[static_cast<std::size_t>(lo)].push_back(hi);
    }
  }
  for (std::vector<int>& l : later) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  return later;
}

int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

const SegmentAbstraction& segment_of(const std::vector<Abstraction>& abstractions, const SurfaceRef& r) {
  return abstractions[static_cast<std::size_t>(r.shape)].segments[static_cast<std::size_t>(r.segment)];
}

void check_refs(const std::vector<Abstraction>& abstractions, const std::vector<SurfaceRef>& surfaces) {
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    const SurfaceRef& r = surfaces[i];
    const bool ok = r.shape >= 0 && static_cast<std::size_t>(r.shape) < abstractions.size() && r.segment >= 0 &&
                    static_cast<std::size_t>(r.segment) < abstractions[static_cast<std::size_t>(r.shape)].segments.size() &&
                    r.surface >= 0 &&
                    static_cast<std::size_t>(r.surface) < segment_of(abstractions, r).surfaces.size();
    if (!ok) {
      throw InputError("surface reference " + std::to_string(i) + " (shape " + std::to_string(r.shape) + ", segment " +
                       std::to_string(r.segment) + ", surface " + std::to_string(r.surface) +
                       ") does not name a surface of the abstractions");
    }
  }
}

}  // namespace

bool SeedOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(distance_factor > 0.0) || !std::isfinite(distance_factor)) {
    return fail("distance_factor = " + format_number(distance_factor) + " must be finite and > 0");
  }
  if (samples_per_surface < 8) {
    return fail("samples_per_surface = " + std::to_string(samples_per_surface) + " must be >= 8");
  }
  if (curvature_bins < 3) return fail("curvature_bins = " + std::to_string(curvature_bins) + " must be >= 3");
  if (partner_count < 1) return fail("partner_count = " + std::to_string(partner_count) + " must be >= 1");
  if (all_partners_up_to < 1) {
    return fail("all_partners_up_to = " + std::to_string(all_partners_up_to) + " must be >= 1");
  }
  return true;
}

std::string to_string(SeedPartners partners) {
  switch (partners) {
    case SeedPartners::All:
      return "all";
    case SeedPartners::Nearest:
      return "nearest";
    case SeedPartners::Auto:
      break;
  }
  return "auto";
}

SeedPartners seed_partners_from_string(const std::string& name) {
  if (name == "all") return SeedPartners::All;
  if (name == "nearest") return SeedPartners::Nearest;
  if (name == "auto") return SeedPartners::Auto;
  throw InputError("seed options: partners = '" + name + "' is not one of all, nearest, auto");
}

std::vector<SurfaceRef> list_surfaces(const std::vector<Abstraction>& abstractions) {
  std::vector<SurfaceRef> out;
  for (std::size_t a = 0; a < abstractions.size(); ++a) {
    for (std::size_t s = 0; s < abstractions[a].segments.size(); ++s) {
      for (std::size_t f = 0; f < abstractions[a].segments[s].surfaces.size(); ++f) {
        out.push_back({static_cast<int>(a), static_cast<int>(s), static_cast<int>(f)});
      }
    }
  }
  return out;
}

std::vector<int> seed_clusters(const std::vector<Abstraction>& abstractions, const std::vector<SurfaceRef>& surfaces,
                               const SeedOptions& options, int threads, int* seed_count) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError("seed options: " + why);
  check_refs(abstractions, surfaces);
  const std::size_t n = surfaces.size();

  std::vector<AlignedSurface> aligned(n);
  parallel_for(n, threads, [&](std::size_t i) {
    const SurfaceRef& r = surfaces[i];
    const SegmentAbstraction& segment = segment_of(abstractions, r);
    aligned[i] = align_surface(segment, segment.surfaces[static_cast<std::size_t>(r.surface)], r, options);
  });

  // Abstraction id per entry (one per (shape, segment) pair) and the equivalence class of its
  // segment (the shared segment name).
  std::map<std::pair<int, int>, int> abstraction_index;
  std::vector<int> abstraction_of(n), segment_name_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto key = std::make_pair(surfaces[i].shape, surfaces[i].segment);
    auto it = abstraction_index.emplace(key, static_cast<int>(abstraction_index.size())).first;
    abstraction_of[i] = it->second;
    segment_name_of[i] = segment_of(abstractions, surfaces[i]).segment;
  }

  // Candidate pairs: surfaces of equivalent segments in different abstractions. Every closest-
  // point distance from I to J is at least the gap between their boxes, so D_IJ >= 2 * gap; a
  // pair whose bound is past its threshold cannot join and is not measured. Only pairs that can
  // join (D_IJ <= threshold) are kept, so memory follows the joins, not all pairs.
  for (std::size_t i = 0; i < n; ++i) aligned[i].box = surface_box(aligned[i]);
  std::map<int, std::vector<int>> by_segment_name;
  for (std::size_t i = 0; i < n; ++i) by_segment_name[segment_name_of[i]].push_back(static_cast<int>(i));
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<int>> members_abstractions(n);
  for (std::size_t i = 0; i < n; ++i) members_abstractions[i] = {abstraction_of[i]};
  // Surfaces of different segment names never pair, so each name is joined on its own: the
  // joins are the same as over one list of every pair, and only one name's pairs are held.
  for (const auto& named : by_segment_name) {
    // A named reference, not a structured binding: C++17 lambdas cannot capture bindings.
    const std::vector<int>& list = named.second;
    // The name's abstractions in order (their ids ascend along the list), the list positions of
    // each one's surfaces, and which pairs of them are compared.
    std::vector<int> local_of(list.size());
    std::vector<std::vector<std::size_t>> positions;
    for (std::size_t k = 0; k < list.size(); ++k) {
      if (k == 0 || abstraction_of[static_cast<std::size_t>(list[k])] != abstraction_of[static_cast<std::size_t>(list[k - 1])]) {
        positions.emplace_back();
      }
      local_of[k] = static_cast<int>(positions.size()) - 1;
      positions.back().push_back(k);
    }
    const bool all_pairs = options.partners == SeedPartners::All ||
                           (options.partners == SeedPartners::Auto &&
                            positions.size() <= static_cast<std::size_t>(options.all_partners_up_to));
    std::vector<std::vector<int>> later;  // per abstraction, its partners after it (Nearest)
    if (!all_pairs) {
      std::vector<Eigen::Vector3d> descriptor(positions.size());
      for (std::size_t a = 0; a < positions.size(); ++a) {
        descriptor[a] = segment_dimensions(segment_of(abstractions, surfaces[static_cast<std::size_t>(list[positions[a][0]])]));
      }
      later = nearest_partners(descriptor, options.partner_count, threads);
    }
    std::vector<std::vector<std::pair<int, double>>> joins_of(list.size());  // per i: (j > i, ratio <= 1)
    parallel_for(list.size(), threads, [&](std::size_t k) {
      const auto i = static_cast<std::size_t>(list[k]);
      const AlignedSurface& I = aligned[i];
      auto compare = [&](std::size_t l) {
        const int j = list[l];
        if (abstraction_of[i] == abstraction_of[static_cast<std::size_t>(j)]) return;
        const AlignedSurface& J = aligned[static_cast<std::size_t>(j)];
        const double threshold = options.distance_factor * std::sqrt(2.0 * I.area + 2.0 * J.area);  // YK14 §4.2
        if (!(threshold > 0.0)) return;  // ratio infinity
        const double give_up =
            options.bounds ? threshold * (1.0 + kBoundMargin) + kBoundSlack : std::numeric_limits<double>::infinity();
        if (options.bounds && !I.box.isEmpty() && !J.box.isEmpty() &&
            2.0 * std::sqrt(I.box.squaredExteriorDistance(J.box)) > give_up) {
          return;
        }
        const double ratio = eq1_distance(I, J, give_up) / threshold;
        if (ratio <= 1.0) joins_of[k].emplace_back(j, ratio);
      };
      if (all_pairs) {
        for (std::size_t l = k + 1; l < list.size(); ++l) compare(l);
      } else {
        for (int b : later[static_cast<std::size_t>(local_of[k])]) {
          for (std::size_t l : positions[static_cast<std::size_t>(b)]) compare(l);
        }
      }
    });
    struct Join {
      double ratio;
      std::pair<int, int> pair;
    };
    std::vector<Join> joins;
    for (std::size_t k = 0; k < list.size(); ++k) {
      for (const auto& [j, r] : joins_of[k]) joins.push_back({r, {list[k], j}});
      std::vector<std::pair<int, double>>().swap(joins_of[k]);
    }
    // Joins are made closest first, and a join that would put two surfaces of one abstraction in
    // one seed is refused: a box's +x and -x faces can both be near the same face of a thin
    // box, but a seed must hold at most one surface of each abstraction. Within a pair of
    // abstractions this makes the joins a greedy one-to-one matching on D_IJ.
    std::sort(joins.begin(), joins.end(),
              [](const Join& x, const Join& y) { return std::tie(x.ratio, x.pair) < std::tie(y.ratio, y.pair); });
    for (const Join& join : joins) {
      int a = find_root(parent, join.pair.first), b = find_root(parent, join.pair.second);
      if (a == b) continue;
      std::vector<int>& A = members_abstractions[static_cast<std::size_t>(a)];
      std::vector<int>& B = members_abstractions[static_cast<std::size_t>(b)];
      std::vector<int> both;
      std::set_intersection(A.begin(), A.end(), B.begin(), B.end(), std::back_inserter(both));
      if (!both.empty()) continue;
      if (b < a) std::swap(a, b);
      std::vector<int> merged;
      std::merge(members_abstractions[static_cast<std::size_t>(a)].begin(), members_abstractions[static_cast<std::size_t>(a)].end(),
                 members_abstractions[static_cast<std::size_t>(b)].begin(), members_abstractions[static_cast<std::size_t>(b)].end(),
                 std::back_inserter(merged));
      members_abstractions[static_cast<std::size_t>(a)] = std::move(merged);
      members_abstractions[static_cast<std::size_t>(b)].clear();
      parent[static_cast<std::size_t>(b)] = a;
    }
  }

  std::vector<int> seed(n, -1);
  std::map<int, int> id_of_root;
  for (std::size_t i = 0; i < n; ++i) {
    const int root = find_root(parent, static_cast<int>(i));
    auto it = id_of_root.emplace(root, static_cast<int>(id_of_root.size())).first;
    seed[i] = it->second;
  }
  if (seed_count) *seed_count = static_cast<int>(id_of_root.size());
  return seed;
}

}  // namespace cohandle
