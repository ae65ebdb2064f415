#pragma once
// Surface: the geometry of one handle, a typed part of a segment's abstraction boundary.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/model/mesh.h"

namespace cohandle {

enum class SurfaceFamily { Plane, Sphere, Cylinder, FreeForm };

COHANDLE_EXPORT std::string to_string(SurfaceFamily family);
/// Throws InputError for an unknown name.
COHANDLE_EXPORT SurfaceFamily surface_family_from_string(const std::string& name);

struct Surface {
  std::string name;                    ///< "<segment>:<tag>", tag the dominant outward axis or "radial"
  int segment = -1;                    ///< index into Segmentation::segment_names
  SurfaceFamily family = SurfaceFamily::FreeForm;
  std::vector<double> parameters;      ///< fitted family parameters (plane: n, d; sphere: c, r; cylinder: axis point, axis, r, l)
  std::vector<int> faces;              ///< faces of the abstraction volume that make this surface
  std::string primitive;               ///< what produced it: "box", "cylinder", "sphere" or "wrap"
  std::vector<int> support_faces;      ///< faces of the original shape this surface accounts for
                                       ///< (nearest surface of the segment's abstraction); used to refit
  MatrixX3d samples;                   ///< #S x 3 point samples
  double area = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< mean outward normal
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d pca_frame = Eigen::Matrix3d::Identity();  ///< columns: principal axes
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const Surface& s);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Surface& s);

}  // namespace cohandle
