#pragma once
// contact_gap: how much a deformation changed the distance between parts that touched before
// (the deform.contact_gap_change figure, docs/deformation.md).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

struct ContactGapOptions {
  /// Two segments touch where a vertex of one lies within this distance of the other's
  /// triangles (normalised frame: bounding-box diagonal 1); > 0.
  double tolerance = 0.005;
  /// At most this many contact vertices per segment and pair are measured (every k-th of them in
  /// vertex order); >= 1.
  int samples_per_side = 512;
};

/// One pair of touching segments.
struct ContactPairGap {
  int segment_a = -1;  ///< segment index (face_segment value), segment_a < segment_b
  int segment_b = -1;
  int contact_vertices = 0;  ///< vertices of either segment within the tolerance of the other, before
  int samples = 0;           ///< of them measured
  double gap_before = 0.0;   ///< largest distance of a sample to the other segment, before (<= tolerance)
  double gap_after = 0.0;    ///< largest distance of a sample to the other segment, after
  /// Largest |d_after − d_before| over the samples of A (the distance of A's contact vertices to
  /// B's triangles), and of B; -1 when that side has no contact vertex.
  double change_a_to_b = -1.0;
  double change_b_to_a = -1.0;
  /// The smaller of the two sides' changes (the one side's when the other has none): a part that
  /// slides along its neighbour keeps its contact vertices on it and gives 0; one lifted off,
  /// sunk in or sliding over the edge moves both sides' contacts and gives how far.
  double change = 0.0;
};

struct ContactGapReport {
  double change = 0.0;  ///< largest ContactPairGap::change (0 without contacts)
  std::vector<ContactPairGap> pairs;  ///< by (segment_a, segment_b)
};

/// The change of the contact distances of `rest` (normalised frame) deformed to `deformed` (one
/// row per vertex of rest.V, same frame). Segments are the face labels `face_segment` (one per
/// face, >= 0). For two segments A and B, a contact vertex of A is a vertex of A's faces that no
/// face of B uses and whose distance d to B's triangles is at most `tolerance`; likewise for B.
/// For each sampled contact vertex, d' is the distance of its deformed position to B's deformed
/// triangles; per side the largest |d' − d|, the pair's change the smaller of its two sides' (see
/// ContactPairGap::change), and the report's the max over pairs. Units: the normalised frame. A
/// rigid motion of the whole model gives 0, and so does a part sliding on its neighbour within
/// it; a part moved by δ straight away from a flat contact gives δ. Throws InputError for a face_segment of the wrong size or with a
/// negative label, a deformed matrix with another number of rows, non-finite positions, or bad
/// options.
COHANDLE_EXPORT ContactGapReport contact_gap_change(const Mesh& rest, const std::vector<int>& face_segment,
                                                    const MatrixX3d& deformed, const ContactGapOptions& options = {});

/// contact_gap_change's report written into `figures` (an edit's deform.json): "contact_gap_change"
/// and "contact_pairs" (per pair the segment names, vertex counts, gaps and change); returns the
/// change. Throws what contact_gap_change throws, and InputError for a label without a name.
COHANDLE_EXPORT double add_contact_gap_figures(const Mesh& rest, const std::vector<int>& face_segment,
                                               const std::vector<std::string>& segment_names, const MatrixX3d& deformed,
                                               nlohmann::json& figures);

}  // namespace cohandle
