// YK14 §4.3 surface family constraints.
#include "cohandle/learn/surface_families.h"

#include <algorithm>
#include <cmath>

#include "point_pca.h"

namespace cohandle {

FamilyScores family_scores(const MatrixX3d& samples, bool printed_planarity) {
  FamilyScores scores;
  if (samples.rows() < 3) return scores;
  const Eigen::Vector3d l = detail::point_pca(samples).eigenvalues;
  const double total = l.sum();
  // Relative to the spread: coordinates of the unit-diagonal box make 1e-24 numerical noise.
  if (!(total > 1e-24)) return scores;
  scores.spherical = std::clamp(3.0 * l(2) / total, 0.0, 1.0);  // YK14 C_i^s
  if (printed_planarity) {
    scores.planar = std::clamp(2.0 * (l(1) - l(2)) / total, 0.0, 1.0);  // YK14 C_i^p as printed
  } else if (l(1) > 1e-12 * total) {
    // Collinear points (λ2 ~ 0) are not a plane, hence the guard above.
    scores.planar = std::clamp(1.0 - std::sqrt(l(2) / l(1)), 0.0, 1.0);
  }
  return scores;
}

bool is_cylinder_radial(const Surface& surface) {
  if (surface.primitive != "cylinder") return false;
  const auto colon = surface.name.rfind(':');
  const std::string tag = colon == std::string::npos ? surface.name : surface.name.substr(colon + 1);
  return tag == "radial";
}

ClusterFamily cluster_family(const std::vector<const Surface*>& surfaces, double threshold, bool printed_planarity) {
  ClusterFamily result;
  if (surfaces.empty()) return result;
  int cylinders = 0;
  for (const Surface* s : surfaces) {
    const FamilyScores scores = family_scores(s->samples, printed_planarity);
    result.p_plane += scores.planar;
    result.p_sphere += scores.spherical;
    if (is_cylinder_radial(*s)) ++cylinders;
  }
  const double n = static_cast<double>(surfaces.size());
  result.p_plane /= n;
  result.p_sphere /= n;
  result.p_cylinder = cylinders / n;
  // Candidates in tie-break order; strictly greater keeps the earlier one on ties.
  const std::pair<SurfaceFamily, double> candidates[] = {{SurfaceFamily::Cylinder, result.p_cylinder},
                                                         {SurfaceFamily::Plane, result.p_plane},
                                                         {SurfaceFamily::Sphere, result.p_sphere}};
  double best = -1.0;
  for (const auto& [family, p] : candidates) {
    if (p >= threshold && p > best) {
      best = p;
      result.family = family;
    }
  }
  return result;
}

}  // namespace cohandle
