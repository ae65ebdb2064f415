#pragma once
// Shape: one model of a collection, in its normalised frame.
#include <string>

#include <Eigen/Core>

#include "cohandle/model/mesh.h"

namespace cohandle {

/// Maps normalised coordinates back to the file's: original = scale * normalised + translation.
/// Normalisation centres the bounding box at the origin and makes its diagonal 1.
struct Frame {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;
};

struct Shape {
  std::string id;      ///< unique within the collection (the file stem for loaded models)
  std::string source;  ///< path it was read from, or "generated:<family>" for built-in ones
  Mesh mesh;           ///< in the normalised frame
  Frame frame;
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const Frame& frame);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Frame& frame);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Shape& shape);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Shape& shape);

/// Computes the frame that normalises `mesh` and applies it (V := (V - translation) / scale).
/// Throws InputError when the mesh has no extent (all vertices equal).
COHANDLE_EXPORT Frame normalize(Mesh& mesh);

/// Vertices of `mesh` in the original frame.
COHANDLE_EXPORT MatrixX3d to_original(const MatrixX3d& V, const Frame& frame);

}  // namespace cohandle
