#pragma once
// The 15-D feature x = {e1, e2, e3, n, k} of one surface (HS19 §4.1.1).
#include <Eigen/Core>

#include "cohandle/export.h"
#include "cohandle/model/abstraction.h"

namespace cohandle {

/// x of surface `s` of the segment abstraction whose volume is `volume`, 15 numbers:
///  - 0-8: e1 e2 e3, the unit principal axes of the surface's area distribution (exact second
///    moments of its triangles; of `s.samples` when it lists no faces), by decreasing variance,
///    each with its largest-magnitude component positive. Where variances agree within 5% the
///    eigenvectors are arbitrary, so a canonical basis of that eigenspace is taken from the world
///    axes (the axis closest to it, projected), and the world axes themselves when all agree;
///  - 9-11: n, the area-weighted mean outward normal `s.normal`;
///  - 12-14: k1 k2 k3, the means of the three most frequent of `bins` bins (HS19: 10) of the
///    angle-defect curvatures of the surface's vertices (HS19 Eq. 3.1, on its faces of
///    `volume`) normalised to [-1, 1] per surface (Eq. 3.2); 0 without faces.
/// Never NaN. Throws std::invalid_argument when the surface has neither faces nor samples, a
/// face index is outside the volume, or bins < 3.
COHANDLE_EXPORT Eigen::VectorXd hs19_surface_feature(const Mesh& volume, const Surface& s, int bins = 10);

}  // namespace cohandle
