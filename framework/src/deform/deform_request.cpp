#include "cohandle/deform/deform_request.h"

#include <algorithm>
#include <string>

#include "cohandle/deform/handle_transform.h"
#include "cohandle/deform/silhouette.h"
#include "cohandle/error.h"

namespace cohandle {
namespace {

bool is_length(Dof d) { return d == Dof::Sx || d == Dof::Sy || d == Dof::Sz || d == Dof::R || d == Dof::L; }

// The instance's values after its handle's change from `before` to `after`.
std::map<Dof, double> moved_values(const std::map<Dof, double>& instance, const HandleMotion& motion) {
  std::map<Dof, double> out = instance;
  for (auto& [dof, v] : out) {
    const auto b = motion.before.find(dof), a = motion.after.find(dof);
    if (b == motion.before.end() || a == motion.after.end()) continue;
    if (is_length(dof)) {
      if (b->second != 0) v *= a->second / b->second;
    } else {
      v += a->second - b->second;
    }
  }
  return out;
}

}  // namespace

DeformRequest deform_request(const HandleModel& model, int shape, const Abstraction& abstraction,
                             const std::vector<HandleMotion>& motions) {
  if (shape < 0 || (!model.shape_scale.empty() && shape >= static_cast<int>(model.shape_scale.size()))) {
    throw InputError("deform request: shape " + std::to_string(shape) + " is not in the handle model");
  }
  const double scale = model.shape_scale.empty() ? 1.0 : model.shape_scale[static_cast<std::size_t>(shape)];
  const double floor = static_cast<std::size_t>(shape) < model.shape_floor.size()
                           ? model.shape_floor[static_cast<std::size_t>(shape)]
                           : 0.0;
  DeformRequest request;
  for (const HandleMotion& motion : motions) {
    if (motion.handle < 0 || motion.handle >= static_cast<int>(model.handles.size())) {
      throw InputError("deform request: handle " + std::to_string(motion.handle) + " does not exist (the model has " +
                       std::to_string(model.handles.size()) + ")");
    }
    const Handle& handle = model.handles[static_cast<std::size_t>(motion.handle)];
    // An untouched handle is held; an anchor keeps its pose but may change size (anchor_holds: pose).
    const bool held = motion.role == HandleRole::Untouched;
    for (const HandleInstance& inst : handle.instances) {
      if (inst.shape != shape) continue;
      // HandleInstance::segment indexes Abstraction::segments (see model/handle_model.h).
      const int segment_index = inst.segment;
      if (segment_index < 0 || segment_index >= static_cast<int>(abstraction.segments.size()) || inst.surface < 0 ||
          inst.surface >= static_cast<int>(abstraction.segments[static_cast<std::size_t>(segment_index)].surfaces.size())) {
        throw InputError("deform request: handle '" + handle.name + "' names segment " + std::to_string(inst.segment) +
                         ", surface " + std::to_string(inst.surface) + ", which shape '" + abstraction.shape_id +
                         "' does not have");
      }
      SurfaceTarget target;
      target.segment_index = segment_index;
      target.surface = inst.surface;
      target.role = motion.role;
      if (!held) {
        const Surface& surface =
            abstraction.segments[static_cast<std::size_t>(segment_index)].surfaces[static_cast<std::size_t>(inst.surface)];
        target.transform = handle_transform(surface, inst.values, moved_values(inst.values, motion), scale, floor);
        if (!motion.silhouettes.empty()) {
          const Mesh& volume = abstraction.segments[static_cast<std::size_t>(segment_index)].volume;
          MatrixX3d X = (volume.V * target.transform.linear().transpose()).rowwise() +
                        target.transform.translation().transpose();
          for (std::size_t k = 0; k < motion.silhouettes.size(); ++k) {
            try {
              for (const auto& [v, p] : apply_silhouette(volume.F, surface.faces, X, motion.silhouettes[k])) X.row(v) = p;
            } catch (const InputError& e) {
              throw InputError("deform request: silhouette " + std::to_string(k) + " of handle '" + handle.name +
                               "' (surface '" + surface.name + "' of shape '" + abstraction.shape_id + "'): " + e.message());
            }
          }
          std::vector<int> vertices;
          for (int f : surface.faces) {
            for (int c = 0; c < 3; ++c) vertices.push_back(volume.F(f, c));
          }
          std::sort(vertices.begin(), vertices.end());
          vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
          for (int v : vertices) target.vertex_targets.emplace_back(v, X.row(v).transpose());
        }
      }
      request.targets.push_back(std::move(target));
    }
  }
  return request;
}

}  // namespace cohandle
