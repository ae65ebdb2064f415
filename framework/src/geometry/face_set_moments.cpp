#include "cohandle/geometry/face_set_moments.h"

#include <Eigen/Geometry>

namespace cohandle {

FaceSetMoments face_set_moments(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces) {
  FaceSetMoments m;
  for (int f : faces) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose();
    const Eigen::Vector3d b = V.row(F(f, 1)).transpose();
    const Eigen::Vector3d c = V.row(F(f, 2)).transpose();
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double face_area = 0.5 * cross.norm();
    m.area += face_area;
    m.area_normal += 0.5 * cross;  // area times unit normal
    m.area_centroid += face_area * (a + b + c) / 3.0;
  }
  return m;
}

}  // namespace cohandle
