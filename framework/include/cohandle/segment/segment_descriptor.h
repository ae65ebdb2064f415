#pragma once
// SegmentDescriptor: where a segment sits in its model and how big it is, in the model's
// bounding box frame, so that segments of differently sized models can be compared.
#include <vector>

#include <Eigen/Core>

#include "cohandle/model/mesh.h"

namespace cohandle {

struct SegmentDescriptor {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< area centroid - box centre, per axis / box extent: in [-0.5, 0.5]
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();    ///< segment box extent / model box extent, per axis: in [0, 1]
  double area_share = 0.0;                             ///< segment area / model area
};

/// One descriptor per segment of `face_segment` (#F ids in [0, segment_count)) of `mesh`. An
/// axis along which the model is flat divides by 1 instead of 0. A segment without faces gets
/// a zero descriptor.
COHANDLE_EXPORT std::vector<SegmentDescriptor> describe_segments(const Mesh& mesh, const std::vector<int>& face_segment,
                                                                 int segment_count);

/// |Δcentroid| + 0.5 |Δextent| + |Δ sqrt(area_share)|: anisotropic bounding-box alignment as in
/// YK14 §4.2 (positions and sizes relative to the model's box), plus how much of the model the
/// segment is. The square root keeps small parts (wheels) from all looking alike.
COHANDLE_EXPORT double descriptor_distance(const SegmentDescriptor& a, const SegmentDescriptor& b);

}  // namespace cohandle
