#pragma once
// The point of a triangle nearest to a point, and its distance.
#include <Eigen/Core>

#include "cohandle/export.h"

namespace cohandle {

/// Barycentric weights (w_a, w_b, w_c), each in [0, 1] and summing to 1, of the point of triangle
/// (a, b, c) nearest to `p`. Works for any triangle: a degenerate one (collinear or coincident
/// corners) is treated as its edges. Throws nothing; non-finite input gives non-finite weights.
COHANDLE_EXPORT Eigen::Vector3d closest_triangle_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                             const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Distance (units of the input) from `p` to the nearest point of triangle (a, b, c).
COHANDLE_EXPORT double distance_to_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                            const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace cohandle
