#include "cohandle/learn/surface_truth.h"

#include <map>
#include <string>

#include <Eigen/Geometry>

#include "cohandle/error.h"

namespace cohandle {

std::vector<int> surface_truth_ids(const Collection& collection, const std::vector<Abstraction>& abstractions,
                                   const std::vector<SurfaceRef>& refs) {
  if (!collection.truth) throw InputError("surface truth needs a collection with ground truth (a generated one)");
  const GroundTruth& truth = *collection.truth;
  std::vector<int> ids(refs.size(), -1);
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
    double best = -1;
    for (const auto& [id, w] : weight) {
      if (w > best) {
        best = w;
        ids[k] = id;
      }
    }
  }
  return ids;
}

}  // namespace cohandle
