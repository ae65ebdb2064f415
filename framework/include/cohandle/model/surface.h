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
  /// Fitted family parameters. Plane: nx, ny, nz, d (unit outward n, points x with n·x = d);
  /// sphere: cx, cy, cz, r; cylinder: px, py, pz, ax, ay, az, r, l (p the midpoint of the axis
  /// segment, a the unit axis, l the length cap to cap).
  std::vector<double> parameters;
  std::vector<int> faces;              ///< faces of the abstraction volume that make this surface
  std::string primitive;               ///< what produced it: "box", "cylinder", "sphere" or "wrap"
  std::vector<int> support_faces;      ///< faces of the original shape this surface accounts for
                                       ///< (nearest surface of the segment's abstraction); used to refit
  MatrixX3d samples;                   ///< #S x 3 point samples
  double area = 0.0;
  /// Mean outward normal: the area-weighted mean of the unit outward normals, not renormalised
  /// (unit for a plane, near zero for a closed radial surface).
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d pca_frame = Eigen::Matrix3d::Identity();  ///< columns: principal axes
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const Surface& s);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Surface& s);

}  // namespace cohandle
