#pragma once
// Mesh: a triangle mesh with optional per-face part labels.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "cohandle/export.h"

namespace cohandle {

using MatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct Mesh {
  MatrixX3d V;                      ///< #V x 3 vertex positions
  MatrixX3i F;                      ///< #F x 3 vertex indices, counter-clockwise seen from outside
  std::vector<std::string> labels;  ///< #F part labels, or empty when the mesh has none
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const Mesh& mesh);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Mesh& mesh);

}  // namespace cohandle
