#pragma once
// Collection: the models a handle model is learned from.
#include <optional>
#include <string>
#include <vector>

#include "cohandle/model/ground_truth.h"
#include "cohandle/model/shape.h"

namespace cohandle {

struct Collection {
  std::string category;                 ///< e.g. "cars"
  std::vector<Shape> shapes;            ///< ordered by id
  std::optional<GroundTruth> truth;     ///< present for generated collections
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const Collection& c);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Collection& c);

}  // namespace cohandle
