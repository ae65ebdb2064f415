#pragma once
// Hausdorff distance between two point sets (HS19 Eq. 1).
#include "cohandle/export.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

/// Both directed distances and the symmetric one of HS19 Eq. 1.
struct HausdorffDistance {
  double forward = 0.0;    ///< h(A, B) = max_{a in A} min_{b in B} |a - b|
  double backward = 0.0;   ///< h(B, A)
  double symmetric = 0.0;  ///< H(A, B) = max(h(A, B), h(B, A))
};

/// h(A, B) for point sets `A` (#A x 3) and `B` (#B x 3). Exact: every point of A is compared with
/// the points of B, leaving a point as soon as it is closer to B than the largest distance found
/// so far (it cannot change the maximum), so the cost is O(#A #B) at worst and far less for
/// nearby sets. Throws std::invalid_argument when a set is empty.
COHANDLE_EXPORT double directed_hausdorff(const MatrixX3d& A, const MatrixX3d& B);

/// h(A, B), h(B, A) and H(A, B). Throws std::invalid_argument when a set is empty.
COHANDLE_EXPORT HausdorffDistance hausdorff_distance(const MatrixX3d& A, const MatrixX3d& B);

}  // namespace cohandle
