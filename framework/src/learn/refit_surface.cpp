// YK14 §4.3 co-constrained abstraction: refitting surfaces to their cluster's family.
#include "cohandle/learn/refit_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Dense>

#include "cohandle/error.h"
#include "point_pca.h"

namespace cohandle {
namespace {

Eigen::Vector3d row(const MatrixX3d& P, Eigen::Index i) { return P.row(i).transpose(); }

// Any unit vector orthogonal to a (unit).
Eigen::Vector3d orthogonal(const Eigen::Vector3d& a) {
  const Eigen::Vector3d pick = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return a.cross(pick).normalized();
}

double distance_to_axis(const Eigen::Vector3d& x, const Eigen::Vector3d& p, const Eigen::Vector3d& a) {
  const Eigen::Vector3d q = x - p;
  return (q - q.dot(a) * a).norm();
}

struct Cylinder {
  Eigen::Vector3d p, a;
  double r = 0.0;
};

double cylinder_cost(const MatrixX3d& P, const Cylinder& c, Eigen::VectorXd* residuals = nullptr) {
  double cost = 0.0;
  if (residuals) residuals->resize(P.rows());
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double e = distance_to_axis(row(P, i), c.p, c.a) - c.r;
    if (residuals) (*residuals)(i) = e;
    cost += e * e;
  }
  return cost;
}

// The 5 local coordinates: axis tilt (2), axis point shift across the axis (2), radius.
Cylinder perturb(const Cylinder& c, const Eigen::Vector3d& b1, const Eigen::Vector3d& b2, const Eigen::VectorXd& d) {
  Cylinder out;
  out.a = (c.a + d(0) * b1 + d(1) * b2).normalized();
  out.p = c.p + d(2) * b1 + d(3) * b2;
  out.r = c.r + d(4);
  return out;
}

// Height-field monomials x^i y^j, i + j <= degree, by total degree then decreasing power of x.
Eigen::VectorXd monomials(double x, double y, int degree) {
  Eigen::VectorXd m((degree + 1) * (degree + 2) / 2);
  int k = 0;
  for (int total = 0; total <= degree; ++total) {
    for (int i = total; i >= 0; --i) m(k++) = std::pow(x, i) * std::pow(y, total - i);
  }
  return m;
}

struct HeightField {
  Eigen::VectorXd coefficients;
  double rms = 0.0;
  bool ok = false;
};

HeightField fit_height_field(const Eigen::MatrixXd& xyh, int degree) {
  HeightField hf;
  const Eigen::Index terms = (degree + 1) * (degree + 2) / 2;
  Eigen::MatrixXd A(xyh.rows(), terms);
  for (Eigen::Index i = 0; i < xyh.rows(); ++i) A.row(i) = monomials(xyh(i, 0), xyh(i, 1), degree).transpose();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < terms) return hf;
  hf.coefficients = qr.solve(xyh.col(2));
  hf.rms = std::sqrt((A * hf.coefficients - xyh.col(2)).squaredNorm() / static_cast<double>(xyh.rows()));
  hf.ok = hf.coefficients.allFinite() && std::isfinite(hf.rms);
  return hf;
}

std::size_t points_needed(SurfaceFamily family) {
  switch (family) {
    case SurfaceFamily::Plane: return 3;
    case SurfaceFamily::Sphere: return 4;
    case SurfaceFamily::Cylinder:
    case SurfaceFamily::FreeForm: return 6;
  }
  return 6;
}

}  // namespace

MatrixX3d support_points(const Mesh& mesh, const std::vector<int>& faces) {
  std::vector<int> vertices;
  vertices.reserve(faces.size() * 3);
  for (int f : faces) {
    if (f < 0 || f >= mesh.F.rows()) {
      throw InputError("support face " + std::to_string(f) + " is out of range: the shape mesh has " +
                       std::to_string(mesh.F.rows()) + " faces");
    }
    for (int k = 0; k < 3; ++k) vertices.push_back(mesh.F(f, k));
  }
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  MatrixX3d P(static_cast<Eigen::Index>(vertices.size() + faces.size()), 3);
  Eigen::Index n = 0;
  for (int v : vertices) P.row(n++) = mesh.V.row(v);
  for (int f : faces) P.row(n++) = (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2))) / 3.0;
  return P;
}

SurfaceFit fit_plane(const MatrixX3d& points, const Eigen::Vector3d& outward) {
  SurfaceFit fit;
  fit.family = SurfaceFamily::Plane;
  if (points.rows() < 3) return fit;
  const detail::PointPca pca = detail::point_pca(points);
  if (!(pca.eigenvalues(1) > 1e-12 * std::max(pca.eigenvalues.sum(), 1e-300))) return fit;
  Eigen::Vector3d n = pca.axes.col(2);
  if (n.dot(outward) < 0) n = -n;
  const double d = n.dot(pca.mean);
  fit.parameters = {n.x(), n.y(), n.z(), d};
  fit.rms = std::sqrt(std::max(0.0, pca.eigenvalues(2)));
  fit.ok = std::isfinite(d);
  return fit;
}

SurfaceFit fit_sphere(const MatrixX3d& points) {
  SurfaceFit fit;
  fit.family = SurfaceFamily::Sphere;
  if (points.rows() < 4) return fit;
  Eigen::MatrixXd A(points.rows(), 4);
  Eigen::VectorXd b(points.rows());
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    A.row(i) << 2 * points(i, 0), 2 * points(i, 1), 2 * points(i, 2), 1.0;
    b(i) = points.row(i).squaredNorm();
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 4) return fit;
  const Eigen::Vector4d x = qr.solve(b);
  const Eigen::Vector3d c = x.head<3>();
  const double r2 = x(3) + c.squaredNorm();
  if (!(r2 > 0) || !c.allFinite()) return fit;
  const double r = std::sqrt(r2);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) sum += std::pow((row(points, i) - c).norm() - r, 2);
  fit.parameters = {c.x(), c.y(), c.z(), r};
  fit.rms = std::sqrt(sum / static_cast<double>(points.rows()));
  fit.ok = true;
  return fit;
}

SurfaceFit fit_cylinder(const MatrixX3d& points, const std::vector<double>& initial) {
  SurfaceFit fit;
  fit.family = SurfaceFamily::Cylinder;
  if (points.rows() < 6) return fit;
  const detail::PointPca pca = detail::point_pca(points);
  Cylinder c;
  if (initial.size() >= 8 && Eigen::Vector3d(initial[3], initial[4], initial[5]).norm() > 1e-12) {
    c.p = {initial[0], initial[1], initial[2]};
    c.a = Eigen::Vector3d(initial[3], initial[4], initial[5]).normalized();
    c.r = initial[6];
  } else {
    // The axis is the principal direction around which the distances vary least (relative to
    // their mean): for a short cylinder that is e3, for a long one e1.
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = pca.axes.col(k);
      double sum = 0.0, sum2 = 0.0;
      for (Eigen::Index i = 0; i < points.rows(); ++i) {
        const double d = distance_to_axis(row(points, i), pca.mean, a);
        sum += d;
        sum2 += d * d;
      }
      const double n = static_cast<double>(points.rows());
      const double mean = sum / n;
      const double spread = std::sqrt(std::max(0.0, sum2 / n - mean * mean)) / std::max(mean, 1e-300);
      if (spread < best) {
        best = spread;
        c = {pca.mean, a, mean};
      }
    }
  }
  const double scale = std::max(std::sqrt(pca.eigenvalues.sum()), 1e-9);
  double cost = cylinder_cost(points, c);
  double lambda = 1e-3;
  bool converged = false;
  for (int iteration = 0; iteration < 50 && !converged; ++iteration) {
    const Eigen::Vector3d b1 = orthogonal(c.a);
    const Eigen::Vector3d b2 = c.a.cross(b1);
    Eigen::VectorXd r0;
    cylinder_cost(points, c, &r0);
    // Forward differences: five parameters on a few hundred points cost little, and the
    // analytic Jacobian of the axis tilt is easy to get wrong.
    Eigen::MatrixXd J(points.rows(), 5);
    const double h = 1e-7 * scale;
    for (int k = 0; k < 5; ++k) {
      Eigen::VectorXd d = Eigen::VectorXd::Zero(5);
      d(k) = k < 2 ? 1e-7 : h;
      Eigen::VectorXd rk;
      cylinder_cost(points, perturb(c, b1, b2, d), &rk);
      J.col(k) = (rk - r0) / d(k);
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r0;
    bool improved = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::MatrixXd M = JtJ;
      M.diagonal() += lambda * (JtJ.diagonal().array() + 1e-12).matrix();
      const Eigen::VectorXd step = M.ldlt().solve(-g);
      if (!step.allFinite()) break;
      const Cylinder candidate = perturb(c, b1, b2, step);
      const double candidate_cost = cylinder_cost(points, candidate);
      if (candidate_cost < cost) {
        const double gain = cost - candidate_cost;
        c = candidate;
        cost = candidate_cost;
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
        converged = gain < 1e-14 * (1.0 + cost);
      } else {
        lambda *= 10.0;
      }
    }
    converged = converged || !improved;
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const double t = (row(points, i) - c.p).dot(c.a);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  const Eigen::Vector3d mid = c.p + 0.5 * (lo + hi) * c.a;
  fit.parameters = {mid.x(), mid.y(), mid.z(), c.a.x(), c.a.y(), c.a.z(), std::abs(c.r), hi - lo};
  fit.rms = std::sqrt(cost / static_cast<double>(points.rows()));
  fit.ok = c.r != 0.0 && std::all_of(fit.parameters.begin(), fit.parameters.end(), [](double v) { return std::isfinite(v); });
  return fit;
}

SurfaceFit fit_free_form(const MatrixX3d& points, const Eigen::Vector3d& outward, double cubic_gain) {
  SurfaceFit fit;
  fit.family = SurfaceFamily::FreeForm;
  if (points.rows() < 6) return fit;
  const detail::PointPca pca = detail::point_pca(points);
  Eigen::Vector3d u = pca.axes.col(0), v = pca.axes.col(1), w = pca.axes.col(2);
  if (w.dot(outward) < 0) {
    w = -w;
    v = -v;  // keeps (u, v, w) right-handed
  }
  Eigen::MatrixXd xyh(points.rows(), 3);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d q = row(points, i) - pca.mean;
    xyh.row(i) << q.dot(u), q.dot(v), q.dot(w);
  }
  HeightField best = fit_height_field(xyh, 2);
  int degree = 2;
  if (points.rows() >= 20) {
    const HeightField cubic = fit_height_field(xyh, 3);
    // A quadratic that already fits to 1e-4 of the patch size leaves nothing for a cubic to gain.
    const bool quadratic_fits = best.ok && best.rms <= 1e-4 * std::sqrt(pca.eigenvalues(0));
    if (cubic.ok && !quadratic_fits && (!best.ok || cubic.rms <= cubic_gain * best.rms)) {
      best = cubic;
      degree = 3;
    }
  }
  if (!best.ok) return fit;
  fit.parameters = {pca.mean.x(), pca.mean.y(), pca.mean.z(), u.x(), u.y(), u.z(), v.x(), v.y(), v.z(),
                    w.x(),        w.y(),        w.z(),        static_cast<double>(degree)};
  for (Eigen::Index k = 0; k < best.coefficients.size(); ++k) fit.parameters.push_back(best.coefficients(k));
  fit.rms = best.rms;
  fit.ok = true;
  return fit;
}

MatrixX3d project_onto(const SurfaceFit& fit, const MatrixX3d& points) {
  if (!fit.ok) return points;
  const std::vector<double>& q = fit.parameters;
  MatrixX3d out = points;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d x = row(points, i);
    Eigen::Vector3d y = x;
    switch (fit.family) {
      case SurfaceFamily::Plane: {
        const Eigen::Vector3d n(q[0], q[1], q[2]);
        y = x - (n.dot(x) - q[3]) * n;
        break;
      }
      case SurfaceFamily::Sphere: {
        const Eigen::Vector3d c(q[0], q[1], q[2]);
        if ((x - c).norm() > 0) y = c + q[3] * (x - c).normalized();
        break;
      }
      case SurfaceFamily::Cylinder: {
        const Eigen::Vector3d p(q[0], q[1], q[2]), a(q[3], q[4], q[5]);
        const double t = (x - p).dot(a);
        const Eigen::Vector3d radial = x - p - t * a;
        if (radial.norm() > 0) y = p + t * a + q[6] * radial.normalized();
        break;
      }
      case SurfaceFamily::FreeForm: {
        const Eigen::Vector3d o(q[0], q[1], q[2]), u(q[3], q[4], q[5]), v(q[6], q[7], q[8]), w(q[9], q[10], q[11]);
        const int degree = static_cast<int>(q[12]);
        const double px = (x - o).dot(u), py = (x - o).dot(v);
        const Eigen::VectorXd m = monomials(px, py, degree);
        const double h = m.dot(Eigen::Map<const Eigen::VectorXd>(q.data() + 13, m.size()));
        y = o + px * u + py * v + h * w;
        break;
      }
    }
    out.row(i) = y.transpose();
  }
  return out;
}

Surface refit_surface(const Surface& surface, const Mesh& original, SurfaceFamily family, double cubic_gain, bool* ok) {
  MatrixX3d points = support_points(original, surface.support_faces);
  if (static_cast<std::size_t>(points.rows()) < points_needed(family)) points = surface.samples;
  SurfaceFit fit;
  switch (family) {
    case SurfaceFamily::Plane: fit = fit_plane(points, surface.normal); break;
    case SurfaceFamily::Sphere: fit = fit_sphere(points); break;
    case SurfaceFamily::Cylinder:
      fit = fit_cylinder(points, surface.family == SurfaceFamily::Cylinder ? surface.parameters : std::vector<double>{});
      break;
    case SurfaceFamily::FreeForm: fit = fit_free_form(points, surface.normal, cubic_gain); break;
  }
  if (ok) *ok = fit.ok;
  if (!fit.ok) return surface;
  Surface out = surface;
  out.family = family;
  out.parameters = fit.parameters;
  out.samples = project_onto(fit, surface.samples);
  if (out.samples.rows() > 0) out.centroid = out.samples.colwise().mean().transpose();
  if (out.samples.rows() >= 3) out.pca_frame = detail::point_pca(out.samples).axes;
  return out;
}

}  // namespace cohandle
