#include "cohandle/deform/moved_abstraction.h"

#include <string>
#include <vector>

#include "cohandle/error.h"

namespace cohandle {

Abstraction moved_abstraction(const Abstraction& abstraction, const DeformRequest& request) {
  Abstraction out = abstraction;
  for (const SurfaceTarget& target : request.targets) {
    if (target.segment_index < 0 || target.segment_index >= static_cast<int>(abstraction.segments.size())) {
      throw InputError("moved abstraction: segment index " + std::to_string(target.segment_index) + " is not in '" +
                       abstraction.shape_id + "' (it has " + std::to_string(abstraction.segments.size()) + ")");
    }
    const SegmentAbstraction& from = abstraction.segments[static_cast<std::size_t>(target.segment_index)];
    SegmentAbstraction& to = out.segments[static_cast<std::size_t>(target.segment_index)];
    if (target.surface < 0 || target.surface >= static_cast<int>(from.surfaces.size())) {
      throw InputError("moved abstraction: surface " + std::to_string(target.surface) + " is not in segment index " +
                       std::to_string(target.segment_index) + " of '" + abstraction.shape_id + "'");
    }
    const Eigen::Index vertices = from.volume.V.rows();
    std::vector<bool> on_surface(static_cast<std::size_t>(vertices), false);
    for (int f : from.surfaces[static_cast<std::size_t>(target.surface)].faces) {
      if (f < 0 || f >= from.volume.F.rows()) {
        throw InputError("moved abstraction: surface '" + from.surfaces[static_cast<std::size_t>(target.surface)].name +
                         "' names face " + std::to_string(f) + " of a volume with " +
                         std::to_string(from.volume.F.rows()));
      }
      for (int c = 0; c < 3; ++c) on_surface[static_cast<std::size_t>(from.volume.F(f, c))] = true;
    }
    for (Eigen::Index v = 0; v < vertices; ++v) {
      if (on_surface[static_cast<std::size_t>(v)]) {
        const Eigen::Vector3d p = from.volume.V.row(v).transpose();
        to.volume.V.row(v) = (target.transform * p).transpose();
      }
    }
    for (const auto& [v, p] : target.vertex_targets) {
      if (v < 0 || v >= vertices) {
        throw InputError("moved abstraction: vertex target " + std::to_string(v) + " of a volume with " +
                         std::to_string(vertices) + " vertices");
      }
      to.volume.V.row(v) = p.transpose();
    }
  }
  return out;
}

}  // namespace cohandle
