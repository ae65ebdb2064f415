#include "cohandle/stages/abstractor.h"
#include "cohandle/stages/clusterer.h"
#include "cohandle/stages/segmenter.h"
#include "cohandle/stages/stage.h"

namespace cohandle {

// Out-of-line destructors give the stage interfaces one home for their vtables and type
// information, so that dynamic_cast works on objects created inside plugins.
Stage::~Stage() = default;
Segmenter::~Segmenter() = default;
Abstractor::~Abstractor() = default;
Clusterer::~Clusterer() = default;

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
