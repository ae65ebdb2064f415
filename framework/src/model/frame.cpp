#include <algorithm>
#include <cmath>

#include "cohandle/error.h"
#include "cohandle/model/shape.h"

namespace cohandle {

Frame normalize(Mesh& mesh) {
  if (mesh.V.rows() == 0) throw InputError("cannot normalise a mesh without vertices");
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff();
  const Eigen::RowVector3d hi = mesh.V.colwise().maxCoeff();
  const double diagonal = (hi - lo).norm();
  // A diagonal this small relative to the coordinates would only amplify rounding noise.
  const double magnitude = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  if (!std::isfinite(diagonal)) {
    throw InputError("cannot normalise the mesh: its bounding-box diagonal overflows (coordinates near the largest "
                     "double); scale the model down in the modelling tool");
  }
  if (diagonal <= 1e-12 * std::max(1.0, magnitude)) {
    throw InputError("cannot normalise a mesh with no extent (all vertices coincide)");
  }
  Frame frame;
  frame.translation = (0.5 * (lo + hi)).transpose();
  frame.scale = diagonal;
  mesh.V.rowwise() -= frame.translation.transpose();
  mesh.V /= frame.scale;
  return frame;
}

MatrixX3d to_original(const MatrixX3d& V, const Frame& frame) {
  MatrixX3d original = V * frame.scale;
  original.rowwise() += frame.translation.transpose();
  return original;
}

}  // namespace cohandle
