#include "cohandle/segment/segment_descriptor.h"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace cohandle {

std::vector<SegmentDescriptor> describe_segments(const Mesh& mesh, const std::vector<int>& face_segment,
                                                 int segment_count) {
  std::vector<SegmentDescriptor> out(segment_count);
  if (mesh.V.rows() == 0) return out;
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff().transpose(), hi = mesh.V.colwise().maxCoeff().transpose();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  Eigen::Vector3d extent = hi - lo;
  for (int k = 0; k < 3; ++k) {
    if (!(extent[k] > 0.0)) extent[k] = 1.0;
  }
  std::vector<Eigen::Vector3d> seg_lo(segment_count, Eigen::Vector3d::Constant(std::numeric_limits<double>::max()));
  std::vector<Eigen::Vector3d> seg_hi(segment_count, Eigen::Vector3d::Constant(std::numeric_limits<double>::lowest()));
  std::vector<Eigen::Vector3d> moment(segment_count, Eigen::Vector3d::Zero());
  std::vector<double> area(segment_count, 0.0);
  std::vector<bool> seen(segment_count, false);
  double total = 0.0;
  for (std::size_t f = 0; f < face_segment.size(); ++f) {
    const int s = face_segment[f];
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose(), b = mesh.V.row(mesh.F(f, 1)).transpose(),
                          c = mesh.V.row(mesh.F(f, 2)).transpose();
    const double A = 0.5 * (b - a).cross(c - a).norm();
    area[s] += A;
    total += A;
    moment[s] += A * (a + b + c) / 3.0;
    seen[s] = true;
    for (const Eigen::Vector3d* p : {&a, &b, &c}) {
      seg_lo[s] = seg_lo[s].cwiseMin(*p);
      seg_hi[s] = seg_hi[s].cwiseMax(*p);
    }
  }
  for (int s = 0; s < segment_count; ++s) {
    if (!seen[s]) continue;
    const Eigen::Vector3d c = area[s] > 0.0 ? Eigen::Vector3d(moment[s] / area[s]) : Eigen::Vector3d(0.5 * (seg_lo[s] + seg_hi[s]));
    out[s].centroid = (c - centre).cwiseQuotient(extent);
    out[s].extent = (seg_hi[s] - seg_lo[s]).cwiseQuotient(extent);
    out[s].area_share = total > 0.0 ? area[s] / total : 0.0;
  }
  return out;
}

double descriptor_distance(const SegmentDescriptor& a, const SegmentDescriptor& b) {
  return (a.centroid - b.centroid).norm() + 0.5 * (a.extent - b.extent).norm() +
         std::abs(std::sqrt(a.area_share) - std::sqrt(b.area_share));
}

}  // namespace cohandle
