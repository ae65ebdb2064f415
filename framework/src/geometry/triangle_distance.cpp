#include "cohandle/geometry/triangle_distance.h"

#include <algorithm>

#include <Eigen/Geometry>

namespace cohandle {

namespace {

// Parameter t in [0, 1] of the point of segment a + t (b − a) nearest to p.
double segment_parameter(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  return len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
}

}  // namespace

Eigen::Vector3d closest_triangle_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                             const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  const double scale2 = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
  if (n2 > 1e-30 * scale2 * scale2) {
    // The projection of p onto the plane; inside the triangle it is the nearest point.
    const Eigen::Vector3d q = p - (p - a).dot(n) / n2 * n;
    const double wa = (b - q).cross(c - q).dot(n) / n2;
    const double wb = (c - q).cross(a - q).dot(n) / n2;
    const double wc = 1.0 - wa - wb;
    if (wa >= 0.0 && wb >= 0.0 && wc >= 0.0) return {wa, wb, wc};
  }
  // Otherwise the nearest point lies on an edge: the best of the three.
  const Eigen::Vector3d corner[3] = {a, b, c};
  Eigen::Vector3d best_w(1.0, 0.0, 0.0);
  double best = (p - a).squaredNorm();
  for (int e = 0; e < 3; ++e) {
    const int i = e, j = (e + 1) % 3;
    const double t = segment_parameter(p, corner[i], corner[j]);
    const double d = (p - (corner[i] + t * (corner[j] - corner[i]))).squaredNorm();
    if (d < best) {
      best = d;
      best_w.setZero();
      best_w(i) = 1.0 - t;
      best_w(j) = t;
    }
  }
  return best_w;
}

double distance_to_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c) {
  const Eigen::Vector3d w = closest_triangle_barycentric(p, a, b, c);
  return (p - (w(0) * a + w(1) * b + w(2) * c)).norm();
}

}  // namespace cohandle
