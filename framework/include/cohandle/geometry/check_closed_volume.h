#pragma once
// check_closed_volume: whether a triangle mesh bounds a volume the way TetGen needs it.
#include <string>

#include "cohandle/export.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

struct VolumeCheck {
  bool ok = false;               ///< every check below passed
  int boundary_edges = 0;        ///< directed edges without their reverse
  int non_manifold_edges = 0;    ///< directed edges used more than once (wrong orientation or > 2 faces)
  int degenerate_faces = 0;      ///< repeated vertex index or area <= 1e-12 * bbox diagonal²
  int duplicate_faces = 0;       ///< faces with the same vertex set as an earlier one
  int unreferenced_vertices = 0;
  double signed_volume = 0.0;    ///< > 0 for an outward-oriented closed mesh
  std::string problem;           ///< the first failed check in words; empty when ok
};

/// Checks that `mesh` (#V x 3, #F x 3) is closed, an edge-manifold with consistent orientation,
/// free of degenerate and duplicate faces and unreferenced vertices, and outward oriented
/// (positive signed volume). Never throws for a bad mesh; indices out of range are a problem.
COHANDLE_EXPORT VolumeCheck check_closed_volume(const Mesh& mesh);

}  // namespace cohandle
