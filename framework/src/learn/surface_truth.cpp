#include "cohandle/learn/surface_truth.h"

#include <algorithm>
#include <map>
#include <string>

#include <Eigen/Geometry>

#include "cohandle/error.h"

namespace cohandle {

namespace {

// Per reference: the leading truth id, its area, the runner-up's area and the total support area.
struct TruthVote {
  int id = -1;
  double best = 0;
  double second = 0;
  double total = 0;
};

std::vector<TruthVote> vote(const Collection& collection, const std::vector<Abstraction>& abstractions,
                            const std::vector<SurfaceRef>& refs) {
  if (!collection.truth) throw InputError("surface truth needs a collection with ground truth (a generated one)");
  const GroundTruth& truth = *collection.truth;
  std::vector<TruthVote> votes(refs.size());
  for (std::size_t k = 0; k < refs.size(); ++k) {
    const SurfaceRef& r = refs[k];
    const auto shape_index = static_cast<std::size_t>(r.shape);
    if (r.shape < 0 || shape_index >= collection.shapes.size() || shape_index >= abstractions.size() ||
        shape_index >= truth.models.size() || r.segment < 0 ||
        static_cast<std::size_t>(r.segment) >= abstractions[shape_index].segments.size() || r.surface < 0 ||
        static_cast<std::size_t>(r.surface) >=
            abstractions[shape_index].segments[static_cast<std::size_t>(r.segment)].surfaces.size()) {
      throw InputError("surface reference " + std::to_string(k) + " names no surface");
    }
    const Shape& shape = collection.shapes[shape_index];
    const auto& face_surface = truth.models[shape_index].face_surface;
    const Surface& s = abstractions[shape_index]
                           .segments[static_cast<std::size_t>(r.segment)]
                           .surfaces[static_cast<std::size_t>(r.surface)];
    std::map<int, double> weight;
    for (int f : s.support_faces) {
      if (f < 0 || f >= shape.mesh.F.rows() || static_cast<std::size_t>(f) >= face_surface.size()) {
        throw InputError("support face " + std::to_string(f) + " of shape '" + shape.id + "' has no truth id");
      }
      const Eigen::Vector3d a = shape.mesh.V.row(shape.mesh.F(f, 0)), b = shape.mesh.V.row(shape.mesh.F(f, 1)),
                            c = shape.mesh.V.row(shape.mesh.F(f, 2));
      weight[face_surface[static_cast<std::size_t>(f)]] += 0.5 * (b - a).cross(c - a).norm();
    }
    // Strictly greater keeps the lowest id on ties: the map iterates in increasing id.
    TruthVote& v = votes[k];
    double best = -1;
    for (const auto& [id, w] : weight) {
      v.total += w;
      if (w > best) {
        v.second = std::max(v.second, std::max(best, 0.0));
        best = w;
        v.id = id;
      } else {
        v.second = std::max(v.second, w);
      }
    }
    v.best = std::max(best, 0.0);
  }
  return votes;
}

}  // namespace

std::vector<int> surface_truth_ids(const Collection& collection, const std::vector<Abstraction>& abstractions,
                                   const std::vector<SurfaceRef>& refs) {
  std::vector<TruthVote> votes = vote(collection, abstractions, refs);
  std::vector<int> ids(votes.size());
  for (std::size_t k = 0; k < votes.size(); ++k) ids[k] = votes[k].id;
  return ids;
}

std::vector<int> surface_truth_classes(const Collection& collection, const std::vector<Abstraction>& abstractions,
                                       const std::vector<SurfaceRef>& refs, double margin) {
  std::vector<TruthVote> votes = vote(collection, abstractions, refs);
  std::vector<int> classes(votes.size(), -1);
  std::map<std::pair<int, std::string>, int> class_ids;
  for (std::size_t k = 0; k < votes.size(); ++k) {
    const TruthVote& v = votes[k];
    if (v.id < 0 || !(v.total > 0) || v.best - v.second < margin * v.total) continue;
    const Surface& s = abstractions[static_cast<std::size_t>(refs[k].shape)]
                           .segments[static_cast<std::size_t>(refs[k].segment)]
                           .surfaces[static_cast<std::size_t>(refs[k].surface)];
    const std::size_t colon = s.name.rfind(':');
    const std::string tag = colon == std::string::npos ? std::string() : s.name.substr(colon + 1);
    classes[k] = class_ids.emplace(std::make_pair(v.id, tag), static_cast<int>(class_ids.size())).first->second;
  }
  return classes;
}

}  // namespace cohandle
