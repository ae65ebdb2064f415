#include "cohandle/segment/compatible_segmentation.h"

#include <atomic>
#include <stdexcept>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/segment/segment_descriptor.h"

namespace cohandle {

bool CompatibleSegmentationOptions::is_valid(std::string* why) const {
  return regions.is_valid(why) && symmetry.is_valid(why) && transfer.is_valid(why);
}

Segmentation compatible_segmentation(const Collection& collection, const CompatibleSegmentationOptions& options,
                                     int threads, const std::function<void(std::size_t, std::size_t)>& progress) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  const std::size_t n = collection.shapes.size();
  std::vector<std::vector<int>> face_segment(n);
  std::vector<ModelSegments> models(n);
  std::atomic<std::size_t> done{0};
  parallel_for(n, threads, [&](std::size_t s) {
    const Shape& shape = collection.shapes[s];
    const Mesh& mesh = shape.mesh;
    if (mesh.F.rows() == 0) throw InputError("shape '" + shape.id + "' has no faces to segment", {shape.source});
    ComponentsCreasesResult regions = segment_components_creases(mesh, options.regions);
    ReflectiveSymmetry symmetry;
    try {
      symmetry = find_reflective_symmetry(mesh, options.symmetry);
    } catch (const InputError&) {
      throw InputError("shape '" + shape.id + "' has no faces of positive area", {shape.source});
    }
    ModelSegments& model = models[s];
    model.segments = describe_segments(mesh, regions.face_segment, regions.segment_count);
    model.box_extent = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).transpose();
    if (symmetry.symmetric()) {
      const ReflectionPlane& plane = symmetry.candidates[symmetry.best];
      model.mirror_axis = plane.axis;
      model.pairs = symmetric_segment_pairs(mesh, regions.face_segment, regions.segment_count, plane,
                                            options.symmetry.tolerance);
    }
    face_segment[s] = std::move(regions.face_segment);
    const std::size_t count = ++done;
    if (progress) progress(count, n);
  });

  const LabelTransfer transfer = transfer_labels(models, options.transfer);
  Segmentation out;
  out.segment_names = transfer.group_names;
  out.symmetric_pairs = transfer.group_pairs;
  out.shapes.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    out.shapes[s].shape_id = collection.shapes[s].id;
    out.shapes[s].face_segment.resize(face_segment[s].size());
    for (std::size_t f = 0; f < face_segment[s].size(); ++f) {
      out.shapes[s].face_segment[f] = transfer.segment_group[s][face_segment[s][f]];
    }
  }
  return out;
}

}  // namespace cohandle
