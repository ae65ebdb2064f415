#include "cohandle/core/format_number.h"
#include "cohandle/geometry/fit_primitives.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

#include "cohandle/error.h"
#include "cohandle/geometry/pca.h"

namespace cohandle {

std::string to_string(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::Box: return "box";
    case PrimitiveKind::Cylinder: return "cylinder";
    case PrimitiveKind::Sphere: return "sphere";
  }
  return "box";
}

std::optional<PrimitiveKind> primitive_kind_from_string(const std::string& name) {
  if (name == "box") return PrimitiveKind::Box;
  if (name == "cylinder") return PrimitiveKind::Cylinder;
  if (name == "sphere") return PrimitiveKind::Sphere;
  return std::nullopt;
}

namespace {

// Signed distance to the boundary of an axis-aligned box (2D or 3D) given the per-axis excess
// |q| - h: the outside part is the length of the positive excess, the inside part the
// largest (least negative) one.
template <int N>
double box_excess_distance(const Eigen::Matrix<double, N, 1>& excess) {
  return excess.cwiseMax(0.0).norm() + std::min(excess.maxCoeff(), 0.0);
}

}  // namespace

double signed_distance(const Primitive& primitive, const Eigen::Vector3d& p) {
  switch (primitive.kind) {
    case PrimitiveKind::Box: {
      const OrientedBox& b = primitive.box;
      Eigen::Vector3d q = b.axes.transpose() * (p - b.center);
      return box_excess_distance<3>(q.cwiseAbs() - b.half_extents);
    }
    case PrimitiveKind::Cylinder: {
      const Cylinder& c = primitive.cylinder;
      Eigen::Vector3d v = p - c.center;
      const double t = v.dot(c.axis);
      const double rho = (v - t * c.axis).norm();
      return box_excess_distance<2>(Eigen::Vector2d(rho - c.radius, std::abs(t) - 0.5 * c.length));
    }
    case PrimitiveKind::Sphere:
      return (p - primitive.sphere.center).norm() - primitive.sphere.radius;
  }
  return 0.0;
}

bool FitPrimitiveOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (!(coverage >= 0.5 && coverage <= 1.0)) return fail("coverage is " + format_number(coverage) + ", must be in [0.5, 1]");
  if (!(tolerance >= 0.0 && tolerance <= 0.1)) return fail("tolerance is " + format_number(tolerance) + ", must be in [0, 0.1]");
  if (!(min_extent >= 1e-4 && min_extent <= 0.5)) {
    return fail("min_extent is " + format_number(min_extent) + ", must be in [1e-4, 0.5]");
  }
  if (!(tie_margin >= 0.0 && tie_margin < 1.0)) return fail("tie_margin is " + format_number(tie_margin) + ", must be in [0, 1)");
  if (!(min_roundness >= 0.0 && min_roundness <= 1.0)) {
    return fail("min_roundness is " + format_number(min_roundness) + ", must be in [0, 1]");
  }
  if (kinds.empty()) return fail("kinds is empty, give at least one primitive");
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (kinds[i] == kinds[j]) return fail("kinds names '" + to_string(kinds[i]) + "' twice");
    }
  }
  return true;
}

namespace {

struct Prepared {
  double diagonal = 0.0;
  Pca frame;
};

Prepared prepare(const SurfaceSamples& samples, const FitPrimitiveOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("invalid FitPrimitiveOptions: " + why);
  const Eigen::Index n = samples.points.rows();
  if (n < 4) throw std::invalid_argument("primitive fits need at least 4 samples, got " + std::to_string(n));
  if (samples.normals.rows() != n) {
    throw std::invalid_argument("samples have " + std::to_string(samples.normals.rows()) + " normals for " +
                                std::to_string(n) + " points");
  }
  Prepared out;
  out.diagonal = (samples.points.colwise().maxCoeff() - samples.points.colwise().minCoeff()).norm();
  out.frame = pca(samples.points);
  if (!(out.diagonal > 0.0) || !std::isfinite(out.diagonal)) {
    throw NumericalError("the samples are all at one point: no primitive fits them");
  }
  if (std::sqrt(out.frame.sigma[1]) <= 1e-6 * std::sqrt(out.frame.sigma[0])) {
    throw NumericalError("the samples lie on a line: no primitive fits them");
  }
  return out;
}

// Order statistics of one coordinate: the trimmed ends of a share `tau` at each side.
struct Sorted {
  std::vector<double> v;
  explicit Sorted(std::vector<double> values) : v(std::move(values)) { std::sort(v.begin(), v.end()); }
  double lower(double tau) const {
    return v[static_cast<std::size_t>(std::floor(tau * static_cast<double>(v.size() - 1)))];
  }
  double upper(double tau) const {
    return v[static_cast<std::size_t>(std::ceil((1.0 - tau) * static_cast<double>(v.size() - 1)))];
  }
};

double coverage_of(const Primitive& p, const SurfaceSamples& samples, double tolerance) {
  Eigen::Index covered = 0;
  for (Eigen::Index i = 0; i < samples.points.rows(); ++i) {
    if (signed_distance(p, samples.points.row(i).transpose()) <= tolerance) ++covered;
  }
  return static_cast<double>(covered) / static_cast<double>(samples.points.rows());
}

double error_of(const Primitive& p, const SurfaceSamples& samples, double diagonal) {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < samples.points.rows(); ++i) {
    sum += std::abs(signed_distance(p, samples.points.row(i).transpose()));
  }
  return sum / static_cast<double>(samples.points.rows()) / diagonal;
}

// The tightest trim that still covers options.coverage of the samples. Coverage falls as the
// trim grows (every extent is a quantile moving inwards), so bisection finds it; τ = 0 bounds
// every sample.
PrimitiveFit trimmed_fit(const std::function<Primitive(double)>& build, const SurfaceSamples& samples,
                         const FitPrimitiveOptions& options, double diagonal) {
  const double tolerance = options.tolerance * diagonal;
  const double tau_max = 0.5 * (1.0 - options.coverage);
  double best_tau = tau_max;
  if (coverage_of(build(tau_max), samples, tolerance) < options.coverage) {
    double lo = 0.0;
    double hi = tau_max;
    for (int it = 0; it < 24; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (coverage_of(build(mid), samples, tolerance) >= options.coverage) lo = mid;
      else hi = mid;
    }
    best_tau = lo;
  }
  PrimitiveFit fit;
  fit.primitive = build(best_tau);
  fit.coverage = coverage_of(fit.primitive, samples, tolerance);
  fit.error = error_of(fit.primitive, samples, diagonal);
  return fit;
}

PrimitiveFit box_in_frame(const SurfaceSamples& samples, const FitPrimitiveOptions& options, double diagonal,
                          const Eigen::Vector3d& origin, const Eigen::Matrix3d& axes) {
  std::vector<Sorted> coords;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> c(static_cast<std::size_t>(samples.points.rows()));
    for (Eigen::Index i = 0; i < samples.points.rows(); ++i) {
      c[static_cast<std::size_t>(i)] = (samples.points.row(i).transpose() - origin).dot(axes.col(k));
    }
    coords.emplace_back(std::move(c));
  }
  const double min_half = 0.5 * options.min_extent * diagonal;
  auto build = [&](double tau) {
    Primitive p;
    p.kind = PrimitiveKind::Box;
    Eigen::Vector3d mid;
    for (int k = 0; k < 3; ++k) {
      const double lo = coords[static_cast<std::size_t>(k)].lower(tau);
      const double hi = coords[static_cast<std::size_t>(k)].upper(tau);
      mid[k] = 0.5 * (lo + hi);
      p.box.half_extents[k] = std::max(0.5 * (hi - lo), min_half);
    }
    p.box.axes = axes;
    p.box.center = origin + axes * mid;
    return p;
  };
  return trimmed_fit(build, samples, options, diagonal);
}

std::string fixed(double v) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << v;
  return s.str();
}

// How round the samples' outline is around the line through `origin` along unit `axis`: the
// samples are projected across the axis and binned by angle into kSectors sectors; the result
// is the smallest sector's largest radius over the largest one's (1 for a circle, cos(π/n) for a
// regular n-gon, 0.707 for a square, 0 when a sector is empty). Only the outline counts, so
// hubs, recesses and other detail inside a wheel do not make it less round.
double outline_roundness(const SurfaceSamples& samples, const Eigen::Vector3d& origin, const Eigen::Vector3d& axis) {
  constexpr int kSectors = 32;
  // Any frame across the axis will do; this one depends only on the axis.
  int k = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(axis[i]) < std::abs(axis[k])) k = i;
  }
  const Eigen::Vector3d u = axis.cross(Eigen::Vector3d::Unit(k)).normalized();
  const Eigen::Vector3d v = axis.cross(u);
  std::vector<double> largest(kSectors, 0.0);
  std::vector<int> count(kSectors, 0);
  const double pi = std::acos(-1.0);
  for (Eigen::Index i = 0; i < samples.points.rows(); ++i) {
    Eigen::Vector3d d = samples.points.row(i).transpose() - origin;
    const double x = d.dot(u);
    const double y = d.dot(v);
    const double rho = std::hypot(x, y);
    if (rho == 0.0) continue;
    int sector = static_cast<int>(std::floor((std::atan2(y, x) + pi) / (2.0 * pi) * kSectors));
    sector = std::min(std::max(sector, 0), kSectors - 1);
    largest[static_cast<std::size_t>(sector)] = std::max(largest[static_cast<std::size_t>(sector)], rho);
    ++count[static_cast<std::size_t>(sector)];
  }
  for (int c : count) {
    if (c < 2) return 0.0;
  }
  const double hi = *std::max_element(largest.begin(), largest.end());
  const double lo = *std::min_element(largest.begin(), largest.end());
  return hi > 0.0 ? lo / hi : 0.0;
}

// Sharpens a candidate axis with the samples' normals: side normals are perpendicular to a
// cylinder's axis and cap normals parallel to it, so the axis minimises
// sum_side (n·a)² - sum_caps (n·a)². PCA axes carry the sampling noise of the points (about a
// degree for a disc of 2000 samples); the normals of a faceted cylinder give its axis exactly.
Eigen::Vector3d refined_axis(const SurfaceSamples& samples, Eigen::Vector3d axis) {
  for (int round = 0; round < 3; ++round) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (Eigen::Index i = 0; i < samples.normals.rows(); ++i) {
      Eigen::Vector3d normal = samples.normals.row(i).transpose();
      const double along = std::abs(normal.dot(axis));
      if (along < 0.3) M += normal * normal.transpose();
      else if (along > 0.9) M -= normal * normal.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(M);
    Eigen::Vector3d next = solver.eigenvectors().col(0).normalized();
    // Only a small correction is a refinement; a jump means the normals do not describe a
    // cylinder around this axis, and the candidate is kept as it is.
    if (std::abs(next.dot(axis)) < 0.99) break;
    axis = next.dot(axis) < 0.0 ? Eigen::Vector3d(-next) : next;
  }
  return axis;
}

PrimitiveFit cylinder_along(const SurfaceSamples& samples, const FitPrimitiveOptions& options, double diagonal,
                            const Eigen::Vector3d& origin, const Eigen::Vector3d& candidate) {
  const Eigen::Vector3d axis = refined_axis(samples, candidate);
  const Eigen::Index n = samples.points.rows();
  std::vector<double> t(static_cast<std::size_t>(n));
  std::vector<double> rho(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Vector3d v = samples.points.row(i).transpose() - origin;
    t[static_cast<std::size_t>(i)] = v.dot(axis);
    rho[static_cast<std::size_t>(i)] = (v - v.dot(axis) * axis).norm();
  }
  Sorted axial(t);
  Sorted radial(rho);
  const double min_extent = options.min_extent * diagonal;
  auto build = [&](double tau) {
    Primitive p;
    p.kind = PrimitiveKind::Cylinder;
    const double lo = axial.lower(tau);
    const double hi = axial.upper(tau);
    p.cylinder.axis = axis;
    p.cylinder.center = origin + 0.5 * (lo + hi) * axis;
    p.cylinder.length = std::max(hi - lo, min_extent);
    p.cylinder.radius = std::max(radial.upper(tau), 0.5 * min_extent);
    return p;
  };
  PrimitiveFit fit = trimmed_fit(build, samples, options, diagonal);
  const double roundness = outline_roundness(samples, origin, axis);
  if (roundness < options.min_roundness) {
    fit.plausible = false;
    fit.note = "the cross-section is not round (outline radius ratio " + fixed(roundness) + " < " +
               fixed(options.min_roundness) + ")";
  }
  return fit;
}

}  // namespace

PrimitiveFit fit_box(const SurfaceSamples& samples, const FitPrimitiveOptions& options) {
  Prepared prepared = prepare(samples, options);
  PrimitiveFit world = box_in_frame(samples, options, prepared.diagonal, prepared.frame.mean, Eigen::Matrix3d::Identity());
  PrimitiveFit principal = box_in_frame(samples, options, prepared.diagonal, prepared.frame.mean, prepared.frame.axes);
  // Prefer the world frame unless the PCA frame is clearly better: man-made parts are mostly
  // axis-aligned, and a cube's PCA axes are arbitrary.
  return principal.error < world.error * (1.0 - 1e-3) ? principal : world;
}

PrimitiveFit fit_cylinder(const SurfaceSamples& samples, const FitPrimitiveOptions& options) {
  Prepared prepared = prepare(samples, options);
  std::vector<Eigen::Vector3d> axes;
  for (int k = 0; k < 3; ++k) axes.push_back(prepared.frame.axes.col(k));
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
    bool repeated = false;
    for (const Eigen::Vector3d& a : axes) repeated = repeated || std::abs(a.dot(e)) > 0.9999;
    if (!repeated) axes.push_back(e);
  }
  std::optional<PrimitiveFit> best;
  for (const Eigen::Vector3d& axis : axes) {
    PrimitiveFit fit = cylinder_along(samples, options, prepared.diagonal, prepared.frame.mean, axis);
    const bool better = !best || (fit.plausible && !best->plausible) ||
                        (fit.plausible == best->plausible && fit.error < best->error);
    if (better) best = fit;
  }
  return *best;
}

PrimitiveFit fit_sphere(const SurfaceSamples& samples, const FitPrimitiveOptions& options) {
  Prepared prepared = prepare(samples, options);
  const Eigen::Index n = samples.points.rows();
  // Algebraic fit in coordinates centred on the mean, for conditioning:
  // |q|² = 2 c·q + k with k = r² - |c|², linear in (c, k).
  Eigen::MatrixXd A(n, 4);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Vector3d q = samples.points.row(i).transpose() - prepared.frame.mean;
    A.row(i) << 2.0 * q.x(), 2.0 * q.y(), 2.0 * q.z(), 1.0;
    b[i] = q.squaredNorm();
  }
  Eigen::Vector4d x = A.colPivHouseholderQr().solve(b);
  Eigen::Vector3d center = prepared.frame.mean + x.head<3>();
  if (!center.allFinite()) center = prepared.frame.mean;

  std::vector<double> distances(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    distances[static_cast<std::size_t>(i)] = (samples.points.row(i).transpose() - center).norm();
  }
  Sorted radial(distances);
  const double min_radius = 0.5 * options.min_extent * prepared.diagonal;
  auto build = [&](double tau) {
    Primitive p;
    p.kind = PrimitiveKind::Sphere;
    p.sphere.center = center;
    p.sphere.radius = std::max(radial.upper(tau), min_radius);
    return p;
  };
  PrimitiveFit fit = trimmed_fit(build, samples, options, prepared.diagonal);

  const double extent_ratio = std::sqrt(prepared.frame.sigma[2] / prepared.frame.sigma[0]);
  double roundness = 1.0;
  for (int k = 0; k < 3; ++k) roundness = std::min(roundness, outline_roundness(samples, center, prepared.frame.axes.col(k)));
  if (extent_ratio < 0.85) {
    fit.plausible = false;
    fit.note = "the extents differ (sqrt(sigma3 / sigma1) = " + fixed(extent_ratio) + " < 0.85)";
  } else if (roundness < options.min_roundness) {
    fit.plausible = false;
    fit.note = "the outline is not round about every principal axis (outline radius ratio " + fixed(roundness) +
               " < " + fixed(options.min_roundness) + ")";
  }
  return fit;
}

PrimitiveChoice fit_primitive(const SurfaceSamples& samples, const FitPrimitiveOptions& options) {
  PrimitiveChoice choice;
  for (PrimitiveKind kind : options.kinds) {
    switch (kind) {
      case PrimitiveKind::Box: choice.candidates.push_back(fit_box(samples, options)); break;
      case PrimitiveKind::Cylinder: choice.candidates.push_back(fit_cylinder(samples, options)); break;
      case PrimitiveKind::Sphere: choice.candidates.push_back(fit_sphere(samples, options)); break;
    }
  }
  const PrimitiveFit* box = nullptr;
  for (const PrimitiveFit& c : choice.candidates) {
    if (c.primitive.kind == PrimitiveKind::Box) box = &c;
  }
  const PrimitiveFit* chosen = box;
  double bar = box ? box->error * (1.0 - options.tie_margin) : std::numeric_limits<double>::infinity();
  for (const PrimitiveFit& c : choice.candidates) {
    if (c.primitive.kind == PrimitiveKind::Box || !c.plausible) continue;
    if (c.error < bar && (chosen == box || c.error < chosen->error)) chosen = &c;
  }
  if (chosen == nullptr) {
    for (const PrimitiveFit& c : choice.candidates) {
      if (chosen == nullptr || c.error < chosen->error) chosen = &c;
    }
  }
  choice.chosen = *chosen;
  return choice;
}

}  // namespace cohandle
