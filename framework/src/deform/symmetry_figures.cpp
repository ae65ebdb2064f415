// Mirror symmetry of segment pairs and self-mirrored segments before and after a deformation.
#include "cohandle/deform/symmetry_figures.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "cohandle/error.h"

namespace cohandle {

namespace {

// A segment whose centroid and box centre lie this close to x = 0 at rest (normalised frame)
// counts as its own mirror image.
constexpr double kSelfMirroredTolerance = 0.005;

struct SegmentBox {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d min = Eigen::Vector3d::Constant(1e300);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-1e300);
  std::size_t count = 0;
};

}  // namespace

double symmetry_error(const Mesh& mesh, const std::vector<int>& face_segment,
                      const std::vector<std::pair<int, int>>& symmetric_pairs, const MatrixX3d& V) {
  if (face_segment.size() != static_cast<std::size_t>(mesh.F.rows())) {
    throw InputError("symmetry figures: " + std::to_string(face_segment.size()) + " segment ids for " +
                     std::to_string(mesh.F.rows()) + " faces");
  }
  if (V.rows() != mesh.V.rows()) {
    throw InputError("symmetry figures: " + std::to_string(V.rows()) + " vertices for a mesh of " + std::to_string(mesh.V.rows()));
  }
  // Each vertex counts once per segment that uses it, in vertex order (deterministic sums).
  std::map<int, std::set<int>> vertices_of;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) vertices_of[face_segment[static_cast<std::size_t>(f)]].insert(mesh.F(f, c));
  }
  const auto boxes_of = [&](const MatrixX3d& X) {
    std::map<int, SegmentBox> boxes;
    for (const auto& [segment, vertices] : vertices_of) {
      SegmentBox& b = boxes[segment];
      for (int v : vertices) {
        const Eigen::Vector3d p = X.row(v).transpose();
        b.sum += p;
        b.min = b.min.cwiseMin(p);
        b.max = b.max.cwiseMax(p);
        ++b.count;
      }
    }
    return boxes;
  };
  const std::map<int, SegmentBox> boxes = boxes_of(V);
  // How far a segment's vertex centroid and bounding-box centre are from the plane x = 0.
  const auto off_plane = [](const SegmentBox& b) {
    return std::max(std::abs(b.sum.x() / static_cast<double>(b.count)), std::abs(0.5 * (b.min.x() + b.max.x())));
  };
  std::set<int> paired;
  for (const auto& [a, b] : symmetric_pairs) paired.insert({a, b});
  double worst = 0.0;
  // A segment in no pair that is its own mirror image on the rest mesh (a scooter's wheel, a car's
  // body) must stay centred on the plane.
  for (const auto& [segment, rest] : boxes_of(mesh.V)) {
    if (paired.count(segment) || off_plane(rest) > kSelfMirroredTolerance) continue;
    worst = std::max(worst, off_plane(boxes.at(segment)));
  }
  for (const auto& [a, b] : symmetric_pairs) {
    auto ia = boxes.find(a), ib = boxes.find(b);
    if (ia == boxes.end() || ib == boxes.end()) continue;
    Eigen::Vector3d ca = ia->second.sum / static_cast<double>(ia->second.count);
    const Eigen::Vector3d cb = ib->second.sum / static_cast<double>(ib->second.count);
    ca.x() = -ca.x();
    const Eigen::Vector3d extent_a = ia->second.max - ia->second.min, extent_b = ib->second.max - ib->second.min;
    worst = std::max({worst, (ca - cb).norm(), (extent_a - extent_b).cwiseAbs().maxCoeff()});
  }
  return worst;
}

double add_symmetry_figures(const Mesh& rest, const std::vector<int>& face_segment,
                            const std::vector<std::pair<int, int>>& symmetric_pairs, const MatrixX3d& deformed,
                            nlohmann::json& figures) {
  const double before = symmetry_error(rest, face_segment, symmetric_pairs, rest.V);
  const double after = symmetry_error(rest, face_segment, symmetric_pairs, deformed);
  figures["symmetry_error_before"] = before;
  figures["symmetry_error_after"] = after;
  figures["symmetry_change"] = after - before;
  return after - before;
}

}  // namespace cohandle
