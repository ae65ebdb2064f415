#pragma once
// Global reflective symmetry of a model and the pairs of segments it mirrors into each other
// (YK14 §4.1 computes the global symmetries of each model; left and right wheels are a pair).
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cohandle/model/mesh.h"

namespace cohandle {

struct COHANDLE_EXPORT SymmetryOptions {
  /// A plane is accepted when the mean distance from the mirrored surface samples to the
  /// surface is at most this fraction of the bounding-box diagonal, in (0, 0.5].
  double tolerance = 0.01;
  /// Also test the planes orthogonal to the principal axes of the surface (for models that
  /// are not axis-aligned).
  bool pca_axes = false;
  /// Surface samples per model, in [16, 1e6].
  int samples = 3000;

  bool is_valid(std::string* why) const;
};

struct ReflectionPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< unit; its largest component is positive
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< a point on the plane
  /// Mean mirrored-sample distance / bounding-box diagonal (each sample's distance capped). The
  /// test of a plane stops once the score must exceed the tolerance; its score is then a lower
  /// bound that exceeds the tolerance.
  double score = 0.0;
  int axis = -1;       ///< 0, 1, 2 for a plane orthogonal to x, y, z; -1 for a PCA plane
};

struct ReflectiveSymmetry {
  std::vector<ReflectionPlane> candidates;  ///< every plane tested, in test order
  int best = -1;  ///< index into candidates of the accepted plane with the lowest score, or -1

  bool symmetric() const { return best >= 0; }
};

/// Tests the planes through the bounding-box centre and through the area centroid orthogonal
/// to x, y and z (and to the principal axes when asked). Samples are placed deterministically
/// (area-stratified, low-discrepancy barycentrics). Throws std::invalid_argument for invalid
/// options and InputError for a mesh without faces of positive area.
COHANDLE_EXPORT ReflectiveSymmetry find_reflective_symmetry(const Mesh& mesh, const SymmetryOptions& options);

/// The point reflected in `plane`.
COHANDLE_EXPORT Eigen::Vector3d reflect(const Eigen::Vector3d& p, const ReflectionPlane& plane);

/// Pairs (a, b) of distinct segments of `face_segment` (#F ids in [0, segment_count)) that
/// `plane` mirrors into each other: mirrored centroids close and the mean distance from one's
/// mirrored samples to the other (both ways) at most `tolerance` × bounding-box diagonal. `a`
/// is the one on the side the normal points to. Each segment is in at most one pair; the best
/// matches are taken first. Sorted by `a`.
COHANDLE_EXPORT std::vector<std::pair<int, int>> symmetric_segment_pairs(const Mesh& mesh,
                                                                         const std::vector<int>& face_segment,
                                                                         int segment_count,
                                                                         const ReflectionPlane& plane,
                                                                         double tolerance);

}  // namespace cohandle
