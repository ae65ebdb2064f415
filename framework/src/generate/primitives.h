#pragma once
// Parametric primitives the families are built from. Each adds one closed, outward-oriented
// surface to a MeshAssembler, tessellated at the resolution given.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "mesh_assembler.h"

namespace cohandle::generate_internal {

/// Tessellation count for a feature that has `base` segments at density 1: grows with
/// sqrt(density) so that the vertex count grows linearly with density. Never below `minimum`.
int resolution(double density, int base, int minimum = 3);

/// Surface ids of a box-like primitive, by the dominant outward axis in its local frame.
struct AxisSurfaces {
  int plus_x, minus_x, plus_y, minus_y, plus_z, minus_z;
  static AxisSurfaces all(int id) { return {id, id, id, id, id, id}; }
};

/// Superellipsoid with semi-axes `semi` around `centre`, poles on the y axis. `e_vertical`
/// and `e_horizontal` are the shape exponents (1 = ellipsoid, towards 0 = box). Rings are
/// spaced by arc length so boxy shapes keep even triangles; `latitudes` is rounded up to an
/// even number and `longitudes` to a multiple of 4.
void add_superellipsoid(MeshAssembler& mesh, const Eigen::Vector3d& centre, const Eigen::Vector3d& semi,
                        double e_vertical, double e_horizontal, int latitudes, int longitudes,
                        const AxisSurfaces& surfaces);

/// Cylinder from `p0` to `p1`: `side` on the mantle, `cap0` / `cap1` on the discs at p0 / p1.
void add_cylinder(MeshAssembler& mesh, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double radius, int around,
                  int along, int cap_rings, int side, int cap0, int cap1);

/// Torus around `axis` through `centre`: `major` radius of the centre line, `minor` of the tube.
void add_torus(MeshAssembler& mesh, const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double major,
               double minor, int around_major, int around_minor, int surface);

/// Arch over the x axis through `centre`: the annulus sector r in [r_inner, r_outer], angle in
/// [0, pi] measured from +z towards +y, extruded over x in [x0, x1].
struct ArchSurfaces {
  int inner, outer, side_x0, side_x1, ends;
};
void add_arch(MeshAssembler& mesh, const Eigen::Vector3d& centre, double r_inner, double r_outer, double x0, double x1,
              int arc, int radial, int across, const ArchSurfaces& surfaces);

/// Symmetric NACA 4-digit slab (closed trailing edge), e.g. a wing. The root leading edge is at
/// `root_le`; the span runs along `span_dir` for `span`; chords run along `chord_dir` and
/// thickness along `thick_dir` (unit vectors, mutually orthogonal). The tip leading edge is
/// moved `sweep` along chord_dir and `rise` along thick_dir.
struct SlabSurfaces {
  int upper, lower, root, tip;  ///< upper = the +thick_dir side
};
struct SlabShape {
  Eigen::Vector3d root_le, span_dir, chord_dir, thick_dir;
  double span = 1.0, root_chord = 1.0, tip_chord = 1.0, sweep = 0.0, rise = 0.0, thickness = 0.12;
};
void add_airfoil_slab(MeshAssembler& mesh, const SlabShape& shape, int chordwise, int spanwise,
                      const SlabSurfaces& surfaces);

/// Two unit vectors completing `axis` (unit) to a right-handed orthonormal frame.
std::array<Eigen::Vector3d, 2> perpendicular_frame(const Eigen::Vector3d& axis);

}  // namespace cohandle::generate_internal
