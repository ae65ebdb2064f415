// The change of the distances between segments that touched before a deformation.
#include "cohandle/deform/contact_gap.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>

#include <Eigen/Geometry>

#include "cohandle/error.h"
#include "cohandle/geometry/triangle_distance.h"

namespace cohandle {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The triangles of one segment binned in a uniform grid by their bounding boxes, for nearest
// distance queries. The cell is about the size of a triangle (at least `min_cell`), so that a
// query near the surface looks at a few triangles.
class FaceGrid {
 public:
  FaceGrid(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces, double min_cell) : V_(V), F_(F) {
    lo_ = Eigen::Vector3d::Constant(kInfinity);
    Eigen::Vector3d hi = -lo_;
    double extent_sum = 0.0;
    for (int f : faces) {
      Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = a;
      for (int c = 1; c < 3; ++c) {
        a = a.cwiseMin(V.row(F(f, c)).transpose());
        b = b.cwiseMax(V.row(F(f, c)).transpose());
      }
      lo_ = lo_.cwiseMin(a);
      hi = hi.cwiseMax(b);
      extent_sum += (b - a).maxCoeff();
    }
    const double side = std::max((hi - lo_).maxCoeff(), 1e-12);
    const double mean_extent = faces.empty() ? side : extent_sum / static_cast<double>(faces.size());
    // At most 1024 cells along a side.
    h_ = std::max({mean_extent, min_cell, side / 1024.0});
    for (int k = 0; k < 3; ++k) dims_(k) = std::max(1, static_cast<int>(std::ceil((hi(k) - lo_(k)) / h_)));
    std::vector<std::pair<std::int64_t, int>> entries;
    entries.reserve(2 * faces.size());
    faces_ = faces;
    box_lo_.resize(faces.size());
    box_hi_.resize(faces.size());
    for (std::size_t local = 0; local < faces.size(); ++local) {
      const int f = faces[local];
      Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = a;
      for (int c = 1; c < 3; ++c) {
        a = a.cwiseMin(V.row(F(f, c)).transpose());
        b = b.cwiseMax(V.row(F(f, c)).transpose());
      }
      box_lo_[local] = a;
      box_hi_[local] = b;
      const Eigen::Vector3i ca = cell_of(a), cb = cell_of(b);
      for (int x = ca(0); x <= cb(0); ++x)
        for (int y = ca(1); y <= cb(1); ++y)
          for (int z = ca(2); z <= cb(2); ++z) entries.emplace_back(key(x, y, z), static_cast<int>(local));
    }
    // Cells as sorted keys with their faces in one array (faces in increasing order per cell).
    std::sort(entries.begin(), entries.end());
    cell_faces_.reserve(entries.size());
    for (const auto& [k, f] : entries) {
      if (keys_.empty() || keys_.back() != k) {
        keys_.push_back(k);
        cell_start_.push_back(static_cast<int>(cell_faces_.size()));
      }
      cell_faces_.push_back(f);
    }
    cell_start_.push_back(static_cast<int>(cell_faces_.size()));
  }

  struct Hit {
    double distance = kInfinity;
    int face = -1;
  };

  // The nearest binned triangle to p when it is within `limit`; otherwise distance kInfinity.
  Hit nearest(const Eigen::Vector3d& p, double limit) const {
    const Eigen::Vector3i c = cell_of(p);
    Hit best;
    const int max_ring = dims_.maxCoeff() + 1;
    auto visit = [&](int x, int y, int z) {
      const std::int64_t k = key(x, y, z);
      const auto it = std::lower_bound(keys_.begin(), keys_.end(), k);
      if (it == keys_.end() || *it != k) return;
      const std::size_t cell = static_cast<std::size_t>(it - keys_.begin());
      for (int i = cell_start_[cell]; i < cell_start_[cell + 1]; ++i) {
        const std::size_t local = static_cast<std::size_t>(cell_faces_[static_cast<std::size_t>(i)]);
        const int f = faces_[local];
        // A triangle whose bounding box is farther than the best so far cannot be nearer.
        const Eigen::Vector3d outside = (box_lo_[local] - p).cwiseMax(p - box_hi_[local]).cwiseMax(0.0);
        if (outside.squaredNorm() > std::min(best.distance, limit) * std::min(best.distance, limit)) continue;
        const double d = distance_to_triangle(p, V_.row(F_(f, 0)).transpose(), V_.row(F_(f, 1)).transpose(),
                                              V_.row(F_(f, 2)).transpose());
        if (d < best.distance || (d == best.distance && f < best.face)) best = {d, f};
      }
    };
    // p's distance to the faces of its own cell, low and high side per axis: ring r (the cells at
    // Chebyshev distance r from p's) is at least min_k min(low_k, high_k) + (r − 1) h away.
    double to_cell_side = kInfinity;
    for (int k = 0; k < 3; ++k) {
      const double low = p(k) - (lo_(k) + c(k) * h_), high = lo_(k) + (c(k) + 1) * h_ - p(k);
      to_cell_side = std::min({to_cell_side, low, high});
    }
    to_cell_side = std::max(to_cell_side, 0.0);  // p outside the grid: clamped to a border cell
    for (int r = 0; r <= max_ring; ++r) {
      if (r > 0 && to_cell_side + static_cast<double>(r - 1) * h_ > std::min(best.distance, limit)) break;
      for (int x = c(0) - r; x <= c(0) + r; ++x) {
        for (int y = c(1) - r; y <= c(1) + r; ++y) {
          if (std::abs(x - c(0)) == r || std::abs(y - c(1)) == r) {
            for (int z = c(2) - r; z <= c(2) + r; ++z) visit(x, y, z);
          } else {
            visit(x, y, c(2) - r);
            if (r > 0) visit(x, y, c(2) + r);
          }
        }
      }
    }
    if (best.distance > limit) return {};
    return best;
  }

  bool near_box(const Eigen::Vector3d& p, double margin) const {
    const Eigen::Vector3d hi = lo_ + h_ * dims_.cast<double>();
    return (p.array() >= lo_.array() - margin).all() && (p.array() <= hi.array() + margin).all();
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    Eigen::Vector3i c;
    for (int k = 0; k < 3; ++k) {
      c(k) = std::clamp(static_cast<int>(std::floor((p(k) - lo_(k)) / h_)), 0, dims_(k) - 1);
    }
    return c;
  }
  static std::int64_t key(int x, int y, int z) {
    // Cells up to 1024 per side plus the search rings beyond them: 2^21 per coordinate is plenty.
    const std::int64_t offset = std::int64_t(1) << 20;
    return ((static_cast<std::int64_t>(x) + offset) << 42) | ((static_cast<std::int64_t>(y) + offset) << 21) |
           (static_cast<std::int64_t>(z) + offset);
  }

  const MatrixX3d& V_;
  const MatrixX3i& F_;
  Eigen::Vector3d lo_;
  double h_ = 1.0;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Ones();
  std::vector<std::int64_t> keys_;  ///< occupied cells, increasing
  std::vector<int> cell_start_;     ///< per occupied cell its first entry in cell_faces_, and the end
  std::vector<int> cell_faces_;     ///< indices into faces_
  std::vector<int> faces_;                         ///< the binned faces (rows of F)
  std::vector<Eigen::Vector3d> box_lo_, box_hi_;   ///< their bounding boxes
};

}  // namespace

ContactGapReport contact_gap_change(const Mesh& rest, const std::vector<int>& face_segment, const MatrixX3d& deformed,
                                    const ContactGapOptions& options) {
  if (face_segment.size() != static_cast<std::size_t>(rest.F.rows())) {
    throw InputError("contact gaps: " + std::to_string(face_segment.size()) + " segment labels for " +
                     std::to_string(rest.F.rows()) + " faces");
  }
  if (deformed.rows() != rest.V.rows()) {
    throw InputError("contact gaps: the deformed mesh has " + std::to_string(deformed.rows()) + " vertices, the mesh " +
                     std::to_string(rest.V.rows()));
  }
  if (!rest.V.allFinite() || !deformed.allFinite()) throw InputError("contact gaps: non-finite vertex positions");
  if (!(options.tolerance > 0.0) || !std::isfinite(options.tolerance) || options.samples_per_side < 1) {
    throw InputError("contact gaps: the tolerance must be a positive number and samples_per_side at least 1");
  }
  for (Eigen::Index f = 0; f < rest.F.size(); ++f) {
    if (rest.F.data()[f] < 0 || rest.F.data()[f] >= rest.V.rows()) throw InputError("contact gaps: a face names a missing vertex");
  }
  // Faces and vertices per segment.
  std::map<int, std::vector<int>> faces_of;
  for (std::size_t f = 0; f < face_segment.size(); ++f) {
    if (face_segment[f] < 0) throw InputError("contact gaps: face " + std::to_string(f) + " has a negative segment label");
    faces_of[face_segment[f]].push_back(static_cast<int>(f));
  }
  std::map<int, std::vector<int>> vertices_of;
  for (const auto& [segment, faces] : faces_of) {
    std::vector<int>& v = vertices_of[segment];
    for (int f : faces)
      for (int c = 0; c < 3; ++c) v.push_back(rest.F(f, c));
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  // Bounding box of `vertices` at positions X.
  auto box_of = [](const MatrixX3d& X, const std::vector<int>& vertices) {
    Eigen::AlignedBox3d box;
    for (int v : vertices) box.extend(Eigen::Vector3d(X.row(v).transpose()));
    return box;
  };
  // The faces among `faces` whose bounding box at X meets `box`: only they can be the nearest
  // triangle of a point in `box` at a distance they are within.
  auto faces_in = [&](const MatrixX3d& X, const std::vector<int>& faces, const Eigen::AlignedBox3d& box) {
    std::vector<int> out;
    for (int f : faces) {
      Eigen::AlignedBox3d face_box;
      for (int c = 0; c < 3; ++c) face_box.extend(Eigen::Vector3d(X.row(rest.F(f, c)).transpose()));
      if (box.intersects(face_box)) out.push_back(f);
    }
    return out;
  };
  std::map<int, Eigen::AlignedBox3d> rest_box;
  for (const auto& [segment, vertices] : vertices_of) rest_box[segment] = box_of(rest.V, vertices);

  ContactGapReport report;
  for (auto a = faces_of.begin(); a != faces_of.end(); ++a) {
    for (auto b = std::next(a); b != faces_of.end(); ++b) {
      ContactPairGap pair;
      pair.segment_a = a->first;
      pair.segment_b = b->first;
      // The contact vertices of `from` near segment `to`, sampled; the largest change of their
      // distance to `to` (-1 without contact vertices).
      auto measure = [&](int from, int to) {
        const std::vector<int>& theirs = vertices_of.at(to);
        // Only `to`'s triangles near `from` can be within the tolerance of its vertices.
        Eigen::AlignedBox3d near = rest_box.at(from);
        near.min().array() -= options.tolerance;
        near.max().array() += options.tolerance;
        const std::vector<int> candidates = faces_in(rest.V, faces_of.at(to), near);
        if (candidates.empty()) return -1.0;
        const FaceGrid grid(rest.V, rest.F, candidates, options.tolerance);
        struct Contact {
          int vertex;
          double distance;
          int face;  ///< the nearest triangle of `to`
        };
        std::vector<Contact> contact;
        for (int v : vertices_of.at(from)) {
          if (std::binary_search(theirs.begin(), theirs.end(), v)) continue;  // shared: welded, cannot part
          const Eigen::Vector3d p = rest.V.row(v).transpose();
          if (!grid.near_box(p, options.tolerance)) continue;
          const FaceGrid::Hit hit = grid.nearest(p, options.tolerance);
          if (hit.face >= 0) contact.push_back({v, hit.distance, hit.face});
        }
        pair.contact_vertices += static_cast<int>(contact.size());
        if (contact.empty()) return -1.0;
        const std::size_t n = static_cast<std::size_t>(options.samples_per_side);
        const std::size_t stride = (contact.size() + n - 1) / n;
        // After: the rest's nearest triangle, moved, bounds each sample's distance; a nearer
        // triangle must meet the samples' box grown by the largest bound.
        std::vector<std::size_t> samples;
        std::vector<double> bounds;
        Eigen::AlignedBox3d reach;
        double largest_bound = 0.0;
        for (std::size_t k = 0; k < contact.size(); k += stride) {
          const Contact& c = contact[k];
          const Eigen::Vector3d q = deformed.row(c.vertex).transpose();
          const double bound = distance_to_triangle(q, deformed.row(rest.F(c.face, 0)).transpose(),
                                                    deformed.row(rest.F(c.face, 1)).transpose(),
                                                    deformed.row(rest.F(c.face, 2)).transpose());
          samples.push_back(k);
          bounds.push_back(bound);
          reach.extend(q);
          largest_bound = std::max(largest_bound, bound);
        }
        reach.min().array() -= largest_bound;
        reach.max().array() += largest_bound;
        const FaceGrid after_grid(deformed, rest.F, faces_in(deformed, faces_of.at(to), reach), options.tolerance);
        double change = 0.0;
        for (std::size_t s = 0; s < samples.size(); ++s) {
          const Contact& c = contact[samples[s]];
          const Eigen::Vector3d q = deformed.row(c.vertex).transpose();
          const double bound = bounds[s];
          const FaceGrid::Hit hit = after_grid.nearest(q, bound);
          const double after = std::min(bound, hit.distance);
          ++pair.samples;
          pair.gap_before = std::max(pair.gap_before, c.distance);
          pair.gap_after = std::max(pair.gap_after, after);
          change = std::max(change, std::abs(after - c.distance));
        }
        return change;
      };
      pair.change_a_to_b = measure(a->first, b->first);
      pair.change_b_to_a = measure(b->first, a->first);
      if (pair.change_a_to_b >= 0.0 && pair.change_b_to_a >= 0.0) {
        pair.change = std::min(pair.change_a_to_b, pair.change_b_to_a);
      } else {
        pair.change = std::max(pair.change_a_to_b, pair.change_b_to_a);
      }
      if (pair.contact_vertices == 0) continue;
      pair.change = std::max(pair.change, 0.0);
      report.change = std::max(report.change, pair.change);
      report.pairs.push_back(pair);
    }
  }
  return report;
}

double add_contact_gap_figures(const Mesh& rest, const std::vector<int>& face_segment,
                               const std::vector<std::string>& segment_names, const MatrixX3d& deformed,
                               nlohmann::json& figures) {
  const ContactGapReport report = contact_gap_change(rest, face_segment, deformed);
  nlohmann::json pairs = nlohmann::json::array();
  auto name = [&](int segment) {
    if (segment < 0 || static_cast<std::size_t>(segment) >= segment_names.size()) {
      throw InputError("contact gaps: segment label " + std::to_string(segment) + " has no name");
    }
    return segment_names[static_cast<std::size_t>(segment)];
  };
  for (const ContactPairGap& p : report.pairs) {
    pairs.push_back({{"a", name(p.segment_a)},
                     {"b", name(p.segment_b)},
                     {"contact_vertices", p.contact_vertices},
                     {"samples", p.samples},
                     {"gap_before", p.gap_before},
                     {"gap_after", p.gap_after},
                     {"change_a_to_b", p.change_a_to_b},
                     {"change_b_to_a", p.change_b_to_a},
                     {"change", p.change}});
  }
  figures["contact_gap_change"] = report.change;
  figures["contact_pairs"] = pairs;
  return report.change;
}

}  // namespace cohandle
