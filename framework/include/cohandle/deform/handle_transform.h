#pragma once
// From a handle's DOF values before and after an edit to the motion of its surface.
#include <map>

#include <Eigen/Geometry>

#include "cohandle/model/handle_model.h"
#include "cohandle/model/surface.h"

namespace cohandle {

/// The affine map that takes the points of one handle instance's surface from its DOF values
/// `before` to `after` (HandleInstance::values; lengths in the statistics frame, which is the
/// shape's normalised frame times `shape_scale`, HandleModel::shape_scale; ty measured from the
/// normalised height `floor`, HandleModel::shape_floor). In the normalised frame, with c the
/// surface's t before (c = (tx, ty, tz) / shape_scale + (0, floor, 0)):
///
///   x' = c + Δt / shape_scale + R · A · (x − c)
///
/// where A scales along x, y, z by s'/s (1 for an axis with no extent, < 1e-9 of the largest),
/// except that for a cylinder (parameters px py pz ax ay az r l) a changed l scales by l'/l along
/// its axis and a changed r by r'/r across it in place of the spans (which measure the same extents),
/// for a sphere by r'/r; R = Rz(Δθz) · Ry(Δθy) · Rx(Δθx) (degrees). DOFs missing from either map are
/// unchanged. Throws InputError for a non-positive or non-finite shape_scale, a non-finite value, or
/// a non-positive r or l before or after.
COHANDLE_EXPORT Eigen::Affine3d handle_transform(const Surface& surface, const std::map<Dof, double>& before,
                                                 const std::map<Dof, double>& after, double shape_scale,
                                                 double floor = 0.0);

}  // namespace cohandle
