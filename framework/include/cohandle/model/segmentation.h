#pragma once
// Segmentation: per-face segment labels, with names shared across the collection.
//
// Compatible, not consistent: a model may lack a segment that others have.
#include <string>
#include <utility>
#include <vector>

#include "cohandle/export.h"
#include <nlohmann/json_fwd.hpp>

namespace cohandle {

struct ShapeSegmentation {
  std::string shape_id;
  std::vector<int> face_segment;  ///< #F index into Segmentation::segment_names
};

struct Segmentation {
  std::vector<std::string> segment_names;           ///< shared across the collection
  std::vector<ShapeSegmentation> shapes;            ///< in the collection's shape order
  std::vector<std::pair<int, int>> symmetric_pairs; ///< segment ids mirrored into each other
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const ShapeSegmentation& s);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, ShapeSegmentation& s);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Segmentation& s);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Segmentation& s);

}  // namespace cohandle
