#include "cohandle/segment/faces_by_segment.h"
#include "cohandle/stages/abstractor.h"
#include "cohandle/stages/clusterer.h"
#include "cohandle/stages/deformer.h"
#include "cohandle/stages/propagator.h"
#include "cohandle/stages/segmenter.h"
#include "cohandle/stages/stage.h"

namespace cohandle {

// Out-of-line destructors give the stage interfaces one home for their vtables and type
// information, so that dynamic_cast works on objects created inside plugins.
Stage::~Stage() = default;
Segmenter::~Segmenter() = default;
Abstractor::~Abstractor() = default;
SegmentAbstractor::~SegmentAbstractor() = default;

Abstraction SegmentAbstractor::abstract(const Shape& shape, const ShapeSegmentation& segmentation,
                                        const std::vector<std::string>& segment_names, const StageContext& context) {
  const std::vector<std::vector<int>> faces_of = faces_by_segment(shape, segmentation, segment_names);
  Abstraction out;
  out.shape_id = shape.id;
  for (std::size_t s = 0; s < faces_of.size(); ++s) {
    if (faces_of[s].empty()) continue;
    out.segments.push_back(abstract_segment(shape, static_cast<int>(s), segment_names[s], faces_of[s], context));
  }
  return out;
}
Clusterer::~Clusterer() = default;
Propagator::~Propagator() = default;
Deformer::~Deformer() = default;
DeformSession::~DeformSession() = default;

std::string to_string(StageKind kind) {
  switch (kind) {
    case StageKind::Segment: return "segment";
    case StageKind::Abstract: return "abstract";
    case StageKind::Cluster: return "cluster";
    case StageKind::Propagate: return "propagate";
    case StageKind::Deform: return "deform";
  }
  return "unknown";
}

std::optional<StageKind> stage_kind_from_string(const std::string& name) {
  for (StageKind k : {StageKind::Segment, StageKind::Abstract, StageKind::Cluster,
                      StageKind::Propagate, StageKind::Deform}) {
    if (to_string(k) == name) return k;
  }
  return std::nullopt;
}

}  // namespace cohandle
