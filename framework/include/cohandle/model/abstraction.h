#pragma once
// Abstraction: per segment of a shape, a closed triangle volume and its surfaces.
#include <string>
#include <vector>

#include "cohandle/model/surface.h"

namespace cohandle {

struct SegmentAbstraction {
  int segment = -1;               ///< index into Segmentation::segment_names
  Mesh volume;                    ///< closed, watertight
  std::vector<Surface> surfaces;  ///< partition of volume's faces
  double coverage = 0.0;          ///< fraction of the segment's samples within tolerance of the volume
};

struct Abstraction {
  std::string shape_id;
  std::vector<SegmentAbstraction> segments;
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const SegmentAbstraction& s);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, SegmentAbstraction& s);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Abstraction& a);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Abstraction& a);

}  // namespace cohandle
