#pragma once
// Fixtures for the geometry tests: samples of exactly known primitives.
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "cohandle/geometry/primitive_mesh.h"
#include "cohandle/geometry/sample_surface.h"

namespace cohandle::test {

inline std::vector<int> all_faces(const Mesh& mesh) {
  std::vector<int> faces(static_cast<std::size_t>(mesh.F.rows()));
  for (std::size_t i = 0; i < faces.size(); ++i) faces[i] = static_cast<int>(i);
  return faces;
}

inline SurfaceSamples sample_mesh(const Mesh& mesh, int count = 2000, std::uint64_t seed = 7) {
  return sample_surface(mesh.V, mesh.F, all_faces(mesh), count, seed);
}

/// A rotation by `degrees` about the unit axis `axis`.
inline Eigen::Matrix3d rotation(double degrees, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(degrees * std::acos(-1.0) / 180.0, axis.normalized()).toRotationMatrix();
}

inline OrientedBox make_box(const Eigen::Vector3d& center, const Eigen::Vector3d& half, const Eigen::Matrix3d& axes) {
  OrientedBox b;
  b.center = center;
  b.half_extents = half;
  b.axes = axes;
  return b;
}

inline Cylinder make_cylinder(const Eigen::Vector3d& center, const Eigen::Vector3d& axis, double radius, double length) {
  Cylinder c;
  c.center = center;
  c.axis = axis.normalized();
  c.radius = radius;
  c.length = length;
  return c;
}

}  // namespace cohandle::test
