// YK14 §4.3 degree-of-freedom constraints.
#include "cohandle/learn/dof_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "point_pca.h"

namespace cohandle {
namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

bool is_rotation(Dof dof) { return dof == Dof::Rx || dof == Dof::Ry || dof == Dof::Rz; }

// count 0 when neither faces of positive area nor 3 samples are there.
detail::PointPca theta_pca(const Surface& surface, const Mesh* volume) {
  if (volume && !surface.faces.empty()) {
    const detail::PointPca pca = detail::triangle_pca(*volume, surface.faces);
    if (pca.count > 0) return pca;
  }
  if (surface.samples.rows() >= 3) return detail::point_pca(surface.samples);
  return {};
}

// Every face index names a face of `volume` whose vertices exist.
bool surface_faces_in(const Mesh& volume, const std::vector<int>& faces) {
  for (int f : faces) {
    if (f < 0 || f >= volume.F.rows()) return false;
    for (int k = 0; k < 3; ++k) {
      if (volume.F(f, k) < 0 || volume.F(f, k) >= volume.V.rows()) return false;
    }
  }
  return true;
}

}  // namespace

double fold_axial_angle(double degrees) {
  double a = std::fmod(degrees, 180.0);
  if (a > 90.0) a -= 180.0;
  if (a <= -90.0) a += 180.0;
  return a;
}

std::map<Dof, double> surface_dof_values(const Surface& surface, const Mesh* volume) {
  std::map<Dof, double> values;
  const MatrixX3d& S = surface.samples;
  const detail::PointPca pca = theta_pca(surface, volume);
  // The surface's own faces, when given, measure t and s exactly: faces of one box share their
  // spans to the last digit, where samples differ by their spacing.
  const bool exact = volume && !surface.faces.empty() && pca.count > 0 && surface_faces_in(*volume, surface.faces);
  Eigen::Vector3d t = surface.centroid;
  if (exact) {
    t = pca.mean;
  } else if (S.rows() > 0) {
    t = S.colwise().mean().transpose();
  }
  values[Dof::Tx] = t.x();
  values[Dof::Ty] = t.y();
  values[Dof::Tz] = t.z();
  if (pca.count > 0) {
    // e1 of a disc or a cylinder's side is any direction in its plane: no angle to compare.
    if (pca.eigenvalues(0) > 0 && pca.eigenvalues(1) < 0.95 * pca.eigenvalues(0)) {
      const Eigen::Vector3d e1 = pca.axes.col(0);
      const auto angle = [&](double along, double across, Dof dof) {
        if (std::hypot(along, across) >= 0.2) values[dof] = fold_axial_angle(std::atan2(across, along) * kDegrees);
      };
      angle(e1.y(), e1.z(), Dof::Rx);  // yz plane, from y towards z
      angle(e1.z(), e1.x(), Dof::Ry);  // zx plane, from z towards x
      angle(e1.x(), e1.y(), Dof::Rz);  // xy plane, from x towards y
    }
  }
  if (exact) {
    Eigen::RowVector3d lo = Eigen::RowVector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::RowVector3d hi = -lo;
    for (int f : surface.faces) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::RowVector3d v = volume->V.row(volume->F(f, k));
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
    }
    const Eigen::RowVector3d span = hi - lo;
    values[Dof::Sx] = span(0);
    values[Dof::Sy] = span(1);
    values[Dof::Sz] = span(2);
  } else if (S.rows() > 0) {
    const Eigen::RowVector3d span = S.colwise().maxCoeff() - S.colwise().minCoeff();
    values[Dof::Sx] = span(0);
    values[Dof::Sy] = span(1);
    values[Dof::Sz] = span(2);
  }
  const std::vector<double>& p = surface.parameters;
  if (surface.family == SurfaceFamily::Cylinder && p.size() >= 8) {
    values[Dof::R] = p[6];
    values[Dof::L] = p[7];
  } else if (surface.family == SurfaceFamily::Sphere && p.size() >= 4) {
    values[Dof::R] = p[3];
  }
  for (auto it = values.begin(); it != values.end();) it = std::isfinite(it->second) ? std::next(it) : values.erase(it);
  return values;
}

double in_plane_isotropy(const Surface& surface, const Mesh* volume) {
  const detail::PointPca pca = theta_pca(surface, volume);
  if (pca.count == 0) return 0.0;
  const Eigen::Vector3d l = pca.eigenvalues;
  return l(0) > 0 ? l(1) / l(0) : 0.0;
}

DofStatistics dof_statistics(Dof dof, std::vector<double>& values, double threshold, const LearnOptions& options) {
  DofStatistics d;
  d.dof = dof;
  d.count = static_cast<int>(values.size());
  d.threshold = threshold;
  if (values.empty()) return d;
  const double n = static_cast<double>(values.size());
  if (is_rotation(dof)) {
    // Axial data: average the doubled angles on the circle; when they cancel exactly any
    // reference is as good, so take the first value.
    double c = 0.0, s = 0.0;
    for (double a : values) {
      c += std::cos(2.0 * a / kDegrees);
      s += std::sin(2.0 * a / kDegrees);
    }
    const double reference =
        std::hypot(c, s) > 1e-9 * n ? fold_axial_angle(0.5 * std::atan2(s, c) * kDegrees) : fold_axial_angle(values[0]);
    for (double& a : values) a = reference + fold_axial_angle(a - reference);
  }
  double sum = 0.0;
  for (double v : values) sum += v;
  d.mean = sum / n;
  double sq = 0.0;
  for (double v : values) sq += (v - d.mean) * (v - d.mean);
  d.std = values.size() > 1 ? std::sqrt(sq / (n - 1.0)) : 0.0;
  d.min = *std::min_element(values.begin(), values.end());
  d.max = *std::max_element(values.begin(), values.end());
  d.range_min = d.mean - options.range_sigmas * d.std;
  d.range_max = d.mean + options.range_sigmas * d.std;
  if (options.dof_mode == "ranged") {
    d.state = DofState::Ranged;
  } else if (options.dof_mode == "unconstrained") {
    d.state = DofState::Free;
  } else {
    d.state = (d.std <= 0.0 || d.std < threshold) ? DofState::Fixed : DofState::Free;
  }
  return d;
}

void compute_handle_dofs(Handle& handle, const LearnOptions& options) {
  double max_span = 0.0, max_r = 0.0, max_l = 0.0;
  for (const HandleInstance& inst : handle.instances) {
    for (const auto& [dof, v] : inst.values) {
      if (dof == Dof::Sx || dof == Dof::Sy || dof == Dof::Sz) max_span = std::max(max_span, v);
      if (dof == Dof::R) max_r = std::max(max_r, std::abs(v));
      if (dof == Dof::L) max_l = std::max(max_l, std::abs(v));
    }
  }
  handle.dofs.clear();
  for (int k = 0; k < kDofCount; ++k) {
    const Dof dof = static_cast<Dof>(k);
    std::vector<double> values;
    std::vector<double*> slots;
    for (HandleInstance& inst : handle.instances) {
      auto it = inst.values.find(dof);
      if (it == inst.values.end()) continue;
      values.push_back(it->second);
      slots.push_back(&it->second);
    }
    if (values.empty()) continue;
    double threshold = options.translation_std;
    if (is_rotation(dof)) threshold = options.rotation_std_deg;
    if (dof == Dof::Sx || dof == Dof::Sy || dof == Dof::Sz) threshold = options.scale_std * max_span;
    if (dof == Dof::R) threshold = options.scale_std * max_r;
    if (dof == Dof::L) threshold = options.scale_std * max_l;
    handle.dofs.push_back(dof_statistics(dof, values, threshold, options));
    for (std::size_t i = 0; i < slots.size(); ++i) *slots[i] = values[i];
  }
}

}  // namespace cohandle
