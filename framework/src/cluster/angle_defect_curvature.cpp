#include "cohandle/cluster/angle_defect_curvature.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include <Eigen/Geometry>

namespace cohandle {

namespace {

// Interior angle at `p` of the triangle (p, q, r); atan2 stays accurate for thin triangles and
// gives 0 (not NaN) for degenerate ones.
double angle_at(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& r) {
  const Eigen::Vector3d u = q - p, v = r - p;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

}  // namespace

AngleDefectCurvature angle_defect_curvature(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces) {
  std::map<int, int> slot;
  std::map<std::pair<int, int>, int> edge_use;
  for (int f : faces) {
    if (f < 0 || f >= F.rows()) throw std::invalid_argument("angle_defect_curvature: face " + std::to_string(f) + " outside F");
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k), w = F(f, (k + 1) % 3);
      if (v < 0 || v >= V.rows()) throw std::invalid_argument("angle_defect_curvature: vertex " + std::to_string(v) + " outside V");
      slot.emplace(v, 0);
      ++edge_use[{std::min(v, w), std::max(v, w)}];
    }
  }
  AngleDefectCurvature out;
  for (auto& [v, s] : slot) {
    s = static_cast<int>(out.vertices.size());
    out.vertices.push_back(v);
  }
  const Eigen::Index n = static_cast<Eigen::Index>(out.vertices.size());
  out.boundary.assign(static_cast<std::size_t>(n), 0);
  for (const auto& [edge, uses] : edge_use) {
    if (uses != 2) out.boundary[static_cast<std::size_t>(slot[edge.first])] = out.boundary[static_cast<std::size_t>(slot[edge.second])] = 1;
  }
  Eigen::VectorXd angles = Eigen::VectorXd::Zero(n);
  out.area = Eigen::VectorXd::Zero(n);
  for (int f : faces) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(), c = V.row(F(f, 2)).transpose();
    const double third = (b - a).cross(c - a).norm() / 6.0;
    const double theta[3] = {angle_at(a, b, c), angle_at(b, c, a), angle_at(c, a, b)};
    for (int k = 0; k < 3; ++k) {
      const int s = slot[F(f, k)];
      angles[s] += theta[k];
      out.area[s] += third;
    }
  }
  out.defect.resize(n);
  out.curvature.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    // HS19 Eq. 3.1 (Gauss-Bonnet): the integral of K over the vertex's area is its angle defect;
    // a boundary vertex's flat total is π.
    double d = (out.boundary[static_cast<std::size_t>(i)] ? M_PI : 2.0 * M_PI) - angles[i];
    if (std::abs(d) < 1e-10) d = 0.0;
    out.defect[i] = d;
    out.curvature[i] = out.area[i] > 0.0 ? d / out.area[i] : 0.0;
  }
  return out;
}

Eigen::VectorXd normalize_curvature(const Eigen::VectorXd& k) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(k.size());
  if (k.size() == 0) return out;
  const double lo = k.minCoeff(), hi = k.maxCoeff();
  if (!(hi - lo > 1e-12 * std::max(std::abs(lo), std::abs(hi)))) return out;
  for (Eigen::Index i = 0; i < k.size(); ++i) out[i] = std::clamp(2.0 * (k[i] - lo) / (hi - lo) - 1.0, -1.0, 1.0);  // HS19 Eq. 3.2
  return out;
}

}  // namespace cohandle
