#pragma once
// segment_components_creases: YK14 §4.1's initial segmentation of a man-made model: its
// separate parts (connected components of the face graph), cut along crease edges, with
// regions too small to be parts merged away.
#include <string>
#include <vector>

#include "cohandle/model/mesh.h"

namespace cohandle {

struct COHANDLE_EXPORT ComponentsCreasesOptions {
  /// Edges whose dihedral angle (between the two face normals, 0 = flat) exceeds this cut the
  /// component, in degrees, in (0, 180]. 80 keeps coarse curved surfaces (a 6-sided tread, 60°)
  /// and the shallow insets of low-poly wheel rims whole while cutting 90° junctions.
  double crease_angle_deg = 80.0;
  /// Which crease edges cut: "concave" (default: parts fused into each other meet in concave
  /// creases, while box edges and a wheel's tread-to-cap edges are convex and stay inside a
  /// part), "all" (convex ones too) or "none" (components only).
  std::string crease_edges = "concave";
  /// Regions with less than this fraction of the model's area, in [0, 1), are merged into their
  /// largest edge neighbour, or, when they have none, into the nearest region. 0.01 folds lights,
  /// handles and window panes into the body while a car's wheel (2-4 %) stays a part.
  double min_segment_area = 0.01;
  /// Vertices closer than this fraction of the bounding-box diagonal, in [0, 0.1], are one vertex.
  double weld_tolerance = 1e-6;

  /// False, with the option's name, value and bound in `why` (may be null), when out of range.
  bool is_valid(std::string* why) const;
};

struct ComponentsCreasesResult {
  std::vector<int> face_segment;  ///< #F segment ids in [0, segment_count), numbered by first face
  int segment_count = 0;
  int component_count = 0;        ///< connected components after welding
  int crease_edge_count = 0;      ///< edges that cut
  int merged_count = 0;           ///< regions merged away for being smaller than min_segment_area
};

/// Segments `mesh` (#V x 3, #F x 3, consistently oriented for the concave test; labels unused).
/// Faces are connected across edges with exactly two faces (after welding); an edge with more
/// is where separate parts touch and connects nothing. Faces of zero area never cut and are
/// kept with a neighbour. Throws std::invalid_argument
/// when `options` is not valid.
COHANDLE_EXPORT ComponentsCreasesResult segment_components_creases(const Mesh& mesh,
                                                                   const ComponentsCreasesOptions& options);

}  // namespace cohandle
