#include "cohandle/cluster/hausdorff_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cohandle {

double directed_hausdorff(const MatrixX3d& A, const MatrixX3d& B) {
  if (A.rows() == 0 || B.rows() == 0) throw std::invalid_argument("Hausdorff distance of an empty point set");
  double largest = 0.0;  // squared
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < B.rows(); ++j) {
      nearest = std::min(nearest, (A.row(i) - B.row(j)).squaredNorm());
      if (nearest <= largest) break;
    }
    largest = std::max(largest, nearest);
  }
  return std::sqrt(largest);
}

HausdorffDistance hausdorff_distance(const MatrixX3d& A, const MatrixX3d& B) {
  HausdorffDistance d;
  d.forward = directed_hausdorff(A, B);
  d.backward = directed_hausdorff(B, A);
  d.symmetric = std::max(d.forward, d.backward);
  return d;
}

}  // namespace cohandle
