#include "cohandle/segment/faces_by_segment.h"

#include "cohandle/error.h"

namespace cohandle {

std::vector<std::vector<int>> faces_by_segment(const Shape& shape, const ShapeSegmentation& segmentation,
                                               const std::vector<std::string>& segment_names) {
  const Mesh& mesh = shape.mesh;
  if (segmentation.face_segment.size() != static_cast<std::size_t>(mesh.F.rows())) {
    throw InputError("shape '" + shape.id + "' has " + std::to_string(mesh.F.rows()) +
                         " faces but its segmentation labels " + std::to_string(segmentation.face_segment.size()) +
                         "; segment the shape again",
                     {shape.source});
  }
  std::vector<std::vector<int>> faces_of(segment_names.size());
  for (std::size_t f = 0; f < segmentation.face_segment.size(); ++f) {
    const int s = segmentation.face_segment[f];
    if (s < 0 || static_cast<std::size_t>(s) >= segment_names.size()) {
      throw InputError("shape '" + shape.id + "': face " + std::to_string(f) + " has segment " + std::to_string(s) +
                           " but there are " + std::to_string(segment_names.size()) + " segment names",
                       {shape.source});
    }
    faces_of[static_cast<std::size_t>(s)].push_back(static_cast<int>(f));
  }
  return faces_of;
}

}  // namespace cohandle
