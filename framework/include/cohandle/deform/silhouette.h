#pragma once
// Free-form handle edits (YK14 §6): a polyline drawn in an orthographic view of a handle surface
// becomes the displacement of that surface's volume vertices (docs/deformation.md, "Silhouette
// edits").
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"
#include "cohandle/model/edit.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

/// The coordinate axes (0 = x, 1 = y, 2 = z of the normalised frame) of a view's plane.
struct SilhouetteAxes {
  int u = 2;  ///< the polyline's parameter axis
  int v = 1;  ///< the axis the outline moves along
};

/// The axes of `view`: "side" (u, v) = (z, y), "top" (z, x), "front" (x, y). Throws InputError
/// for another name (listing the three).
COHANDLE_EXPORT SilhouetteAxes silhouette_axes(const std::string& view);

/// Checks a silhouette on its own: known view, space ("model", "handle"), outline ("upper",
/// "lower") and far_side ("stay", "follow"); at least two points, all finite, u strictly
/// increasing. Throws InputError saying what is wrong and how to fix it (without a place: the
/// caller knows it).
COHANDLE_EXPORT void check_silhouette(const Silhouette& silhouette);

/// The targets that make one handle surface follow `silhouette`. `faces` are the surface's
/// triangles (rows of `F`), `positions` the current positions of the volume's vertices (#V x 3,
/// normalised frame; the rows of the surface's vertices are read). In the view's plane (u, v)
/// the surface's outline has at each u an upper boundary hi(u) and a lower one lo(u) (max and min
/// of v over the projected triangles crossing u; across a gap between pieces, interpolated
/// linearly). The moving boundary s (hi for outline "upper", lo for "lower") gets the offset
/// Δ(u) along v: in model space Δ(u) = P(u) − s(u) with P the polyline linearly interpolated;
/// in handle space Δ(u) = L·P(ũ), ũ = (u − u_min) / L, L = u_max − u_min the surface's extent
/// along u. Beyond the polyline's ends Δ is that of the nearest end. Each surface vertex i moves
/// by w_i·Δ(u_i) along v, with w_i = 1 for far_side "follow" and, for "stay", the fraction of
/// the way from the opposite boundary to s at u_i (1 where hi = lo, e.g. a flat face seen
/// edge-on). Positions along u and across the view do not change. Returns (vertex, new position)
/// for every vertex of `faces`, increasing. Throws InputError for a bad silhouette
/// (check_silhouette), no faces, face indices out of range, or a surface with no extent along u
/// in the view (below 1e-6 of its own size: seen edge-on).
COHANDLE_EXPORT std::vector<std::pair<int, Eigen::Vector3d>> apply_silhouette(const MatrixX3i& F,
                                                                              const std::vector<int>& faces,
                                                                              const MatrixX3d& positions,
                                                                              const Silhouette& silhouette);

}  // namespace cohandle
