#include "cohandle/deform/handle_transform.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "cohandle/error.h"

namespace cohandle {
namespace {

constexpr double kDegrees = 3.14159265358979323846 / 180.0;

// The value of `dof` in `values`, or `fallback` when it is not there.
double value_or(const std::map<Dof, double>& values, Dof dof, double fallback) {
  const auto it = values.find(dof);
  return it == values.end() ? fallback : it->second;
}

void check_finite(const std::map<Dof, double>& values, const char* which) {
  for (const auto& [dof, v] : values) {
    if (!std::isfinite(v)) {
      throw InputError(std::string("handle transform: ") + which + " value of " + to_string(dof) + " is not finite");
    }
  }
}

// after / before for a positive size; a size that is missing on either side does not change.
double ratio(const std::map<Dof, double>& before, const std::map<Dof, double>& after, Dof dof, const char* what) {
  const auto b = before.find(dof), a = after.find(dof);
  if (b == before.end() || a == after.end()) return 1.0;
  if (!(b->second > 0) || !(a->second > 0)) {
    throw InputError(std::string("handle transform: the ") + what + " must stay positive (" + std::to_string(b->second) +
                     " -> " + std::to_string(a->second) + ")");
  }
  return a->second / b->second;
}

}  // namespace

Eigen::Affine3d handle_transform(const Surface& surface, const std::map<Dof, double>& before,
                                 const std::map<Dof, double>& after, double shape_scale, double floor) {
  if (!(shape_scale > 0) || !std::isfinite(shape_scale)) {
    throw InputError("handle transform: shape scale " + std::to_string(shape_scale) + " must be positive and finite");
  }
  check_finite(before, "before");
  check_finite(after, "after");

  if (!std::isfinite(floor)) throw InputError("handle transform: the floor height is not finite");
  const Eigen::Vector3d t_before(value_or(before, Dof::Tx, surface.centroid.x() * shape_scale),
                                 value_or(before, Dof::Ty, (surface.centroid.y() - floor) * shape_scale),
                                 value_or(before, Dof::Tz, surface.centroid.z() * shape_scale));
  const Eigen::Vector3d t_after(value_or(after, Dof::Tx, t_before.x()), value_or(after, Dof::Ty, t_before.y()),
                                value_or(after, Dof::Tz, t_before.z()));
  const Eigen::Vector3d c = t_before / shape_scale + Eigen::Vector3d(0.0, floor, 0.0);

  // Axis-aligned scaling by the spans; an axis without extent (a plane's normal) is not scaled.
  const Dof spans[3] = {Dof::Sx, Dof::Sy, Dof::Sz};
  double largest = 0.0;
  for (Dof d : spans) largest = std::max(largest, std::abs(value_or(before, d, 0.0)));
  Eigen::Vector3d axis_scale = Eigen::Vector3d::Ones();
  for (int k = 0; k < 3; ++k) {
    const auto b = before.find(spans[k]), a = after.find(spans[k]);
    if (b == before.end() || a == after.end()) continue;
    if (b->second <= 1e-9 * largest || b->second <= 0) continue;
    if (!(a->second >= 0)) {
      throw InputError("handle transform: span " + to_string(spans[k]) + " must not become negative");
    }
    axis_scale(k) = a->second / b->second;
  }
  Eigen::Matrix3d A = axis_scale.asDiagonal();

  const std::vector<double>& p = surface.parameters;
  if (surface.family == SurfaceFamily::Cylinder && p.size() >= 8) {
    Eigen::Vector3d axis(p[3], p[4], p[5]);
    if (axis.norm() > 0) axis.normalize();
    // r and l describe the extents across and along the axis that the spans also measure: where
    // r (l) changes it decides the scaling across (along) the axis, else the spans do, so that
    // a radius and the spans that follow it are not applied twice.
    const double radial = ratio(before, after, Dof::R, "radius");
    const double axial = ratio(before, after, Dof::L, "length");
    const Eigen::Matrix3d along = axis * axis.transpose();
    const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - along;
    const Eigen::Matrix3d A_along = axial != 1.0 ? Eigen::Matrix3d(axial * along) : Eigen::Matrix3d(along * A * along);
    const Eigen::Matrix3d A_across =
        radial != 1.0 ? Eigen::Matrix3d(radial * across) : Eigen::Matrix3d(across * A * across);
    A = A_along + A_across;
  } else if (surface.family == SurfaceFamily::Sphere) {
    A = ratio(before, after, Dof::R, "radius") * A;
  }

  // An angle changes only when it is defined before and after.
  const auto delta_angle = [&](Dof d) {
    const auto b = before.find(d), a = after.find(d);
    return b == before.end() || a == after.end() ? 0.0 : (a->second - b->second) * kDegrees;
  };
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(delta_angle(Dof::Rz), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(delta_angle(Dof::Ry), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(delta_angle(Dof::Rx), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();

  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.linear() = R * A;
  T.translation() = c + (t_after - t_before) / shape_scale - R * A * c;
  return T;
}

}  // namespace cohandle
