#pragma once
// dominant_axis_tags: the stable tags of planar surfaces, "+x", "-z", ... (DESIGN.md: a surface
// is named "<segment>:<tag>", tag the dominant axis of its outward normal).
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"

namespace cohandle {

/// The signed world axis each of `normals` points along most, unique within the list: every
/// (normal, axis) pair is ranked by the normal's component along the axis, and pairs are taken
/// from the highest down, skipping normals already tagged and tags already used. Two normals
/// with the same dominant axis (a box rotated 45°) thus get the axes of their next-largest
/// components. Deterministic: equal scores go to the earlier normal, then to the order
/// +x, -x, +y, -y, +z, -z. Throws std::invalid_argument for more than 6 normals.
COHANDLE_EXPORT std::vector<std::string> dominant_axis_tags(const std::vector<Eigen::Vector3d>& normals);

}  // namespace cohandle
