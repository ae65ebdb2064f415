// The change of the distances between segments that touched before a deformation.
#include "cohandle/deform/contact_gap.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <unordered_map>

#include "cohandle/error.h"
#include "cohandle/geometry/triangle_distance.h"

namespace cohandle {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The triangles of one segment binned in a uniform grid by their bounding boxes, for nearest
// distance queries.
class FaceGrid {
 public:
  FaceGrid(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces) : V_(V), F_(F) {
    lo_ = Eigen::Vector3d::Constant(kInfinity);
    Eigen::Vector3d hi = -lo_;
    for (int f : faces) {
      for (int c = 0; c < 3; ++c) {
        lo_ = lo_.cwiseMin(V.row(F(f, c)).transpose());
        hi = hi.cwiseMax(V.row(F(f, c)).transpose());
      }
    }
    const double diagonal = std::max((hi - lo_).norm(), 1e-12);
    // About 32 cells along the largest side, no cell smaller than 1e-6 of the diagonal.
    h_ = std::max((hi - lo_).maxCoeff() / 32.0, 1e-6 * diagonal);
    for (int k = 0; k < 3; ++k) dims_(k) = std::max(1, static_cast<int>(std::ceil((hi(k) - lo_(k)) / h_)));
    for (int f : faces) {
      Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = a;
      for (int c = 1; c < 3; ++c) {
        a = a.cwiseMin(V.row(F(f, c)).transpose());
        b = b.cwiseMax(V.row(F(f, c)).transpose());
      }
      const Eigen::Vector3i ca = cell_of(a), cb = cell_of(b);
      for (int x = ca(0); x <= cb(0); ++x)
        for (int y = ca(1); y <= cb(1); ++y)
          for (int z = ca(2); z <= cb(2); ++z) cells_[key(x, y, z)].push_back(f);
    }
  }

  // Distance from p to the nearest binned triangle; kInfinity when it is farther than `limit`.
  double nearest(const Eigen::Vector3d& p, double limit) const {
    const Eigen::Vector3i c = cell_of(p);
    double best = kInfinity;
    const int max_ring = dims_.maxCoeff() + 1;
    for (int r = 0; r <= max_ring; ++r) {
      // Cells of ring r are at least (r − 1) h from p.
      if (static_cast<double>(r - 1) * h_ > std::min(best, limit)) break;
      for (int x = c(0) - r; x <= c(0) + r; ++x) {
        for (int y = c(1) - r; y <= c(1) + r; ++y) {
          for (int z = c(2) - r; z <= c(2) + r; ++z) {
            if (std::max({std::abs(x - c(0)), std::abs(y - c(1)), std::abs(z - c(2))}) != r) continue;
            const auto it = cells_.find(key(x, y, z));
            if (it == cells_.end()) continue;
            for (int f : it->second) {
              best = std::min(best, distance_to_triangle(p, V_.row(F_(f, 0)).transpose(), V_.row(F_(f, 1)).transpose(),
                                                         V_.row(F_(f, 2)).transpose()));
            }
          }
        }
      }
    }
    return best <= limit ? best : kInfinity;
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
    return (static_cast<std::int64_t>(x) * 4096 + y) * 4096 + z;  // dims are at most 33 + 1 rings
  }

  const MatrixX3d& V_;
  const MatrixX3i& F_;
  Eigen::Vector3d lo_;
  double h_ = 1.0;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Ones();
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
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
  std::map<int, FaceGrid> rest_grid, deformed_grid;
  for (const auto& [segment, faces] : faces_of) {
    rest_grid.emplace(segment, FaceGrid(rest.V, rest.F, faces));
    deformed_grid.emplace(segment, FaceGrid(deformed, rest.F, faces));
  }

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
        const FaceGrid& grid = rest_grid.at(to);
        std::vector<std::pair<int, double>> contact;
        for (int v : vertices_of.at(from)) {
          if (std::binary_search(theirs.begin(), theirs.end(), v)) continue;  // shared: welded, cannot part
          const Eigen::Vector3d p = rest.V.row(v).transpose();
          if (!grid.near_box(p, options.tolerance)) continue;
          const double d = grid.nearest(p, options.tolerance);
          if (d <= options.tolerance) contact.emplace_back(v, d);
        }
        pair.contact_vertices += static_cast<int>(contact.size());
        if (contact.empty()) return -1.0;
        const std::size_t n = static_cast<std::size_t>(options.samples_per_side);
        const std::size_t stride = (contact.size() + n - 1) / n;
        double change = 0.0;
        for (std::size_t k = 0; k < contact.size(); k += stride) {
          const auto [v, d] = contact[k];
          const double after = deformed_grid.at(to).nearest(deformed.row(v).transpose(), kInfinity);
          ++pair.samples;
          pair.gap_before = std::max(pair.gap_before, d);
          pair.gap_after = std::max(pair.gap_after, after);
          change = std::max(change, std::abs(after - d));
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
