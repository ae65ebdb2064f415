// Free-form handle edits: a view's outline of a handle surface moved onto a drawn polyline.
#include "cohandle/deform/silhouette.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>

#include "cohandle/core/format_number.h"
#include "cohandle/error.h"

namespace cohandle {

namespace {

const char* axis_name(int axis) { return axis == 0 ? "x" : axis == 1 ? "y" : "z"; }

bool one_of(const std::string& value, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    if (value == n) return true;
  }
  return false;
}

// The outline of the projected surface: at u, the smallest and largest v over the triangles the
// line u = const crosses.
struct Bounds {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool empty() const { return lo > hi; }
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

class Outline {
 public:
  Outline(const MatrixX3i& F, const std::vector<int>& faces, const MatrixX3d& X, SilhouetteAxes axes)
      : F_(F), faces_(faces), X_(X), axes_(axes) {}

  // Exact bounds at u (empty where no triangle crosses u).
  Bounds at(double u) const {
    Bounds b;
    for (int f : faces_) {
      for (int e = 0; e < 3; ++e) {
        const int i = F_(f, e), j = F_(f, (e + 1) % 3);
        const double ua = X_(i, axes_.u), ub = X_(j, axes_.u), va = X_(i, axes_.v), vb = X_(j, axes_.v);
        if (u < std::min(ua, ub) || u > std::max(ua, ub)) continue;
        if (ua == ub) {
          b.add(va);
          b.add(vb);
        } else {
          b.add(va + (u - ua) / (ub - ua) * (vb - va));
        }
      }
    }
    return b;
  }

 private:
  const MatrixX3i& F_;
  const std::vector<int>& faces_;
  const MatrixX3d& X_;
  SilhouetteAxes axes_;
};

// Piecewise-linear interpolation of (x_k, y_k), x increasing; constant beyond the ends.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), at) - x.begin());
  const double t = (at - x[k - 1]) / (x[k] - x[k - 1]);
  return y[k - 1] + t * (y[k] - y[k - 1]);
}

}  // namespace

SilhouetteAxes silhouette_axes(const std::string& view) {
  if (view == "side") return {2, 1};
  if (view == "top") return {2, 0};
  if (view == "front") return {0, 1};
  throw InputError("unknown view '" + view +
                   "'; views: side ((u, v) = (z, y)), top ((z, x)), front ((x, y)) of the normalised frame");
}

void check_silhouette(const Silhouette& s) {
  silhouette_axes(s.view);
  if (!one_of(s.space, {"model", "handle"})) {
    throw InputError("unknown space '" + s.space + "'; spaces: model (normalised-frame coordinates), handle (u a "
                     "fraction of the handle's extent, v an offset from its outline)");
  }
  if (!one_of(s.outline, {"upper", "lower"})) {
    throw InputError("unknown outline '" + s.outline + "'; outlines: upper, lower");
  }
  if (!one_of(s.far_side, {"stay", "follow"})) {
    throw InputError("unknown far_side '" + s.far_side + "'; choices: stay, follow");
  }
  if (s.points.size() < 2) {
    throw InputError("a silhouette needs at least 2 points [u, v], got " + std::to_string(s.points.size()));
  }
  for (std::size_t k = 0; k < s.points.size(); ++k) {
    if (!std::isfinite(s.points[k][0]) || !std::isfinite(s.points[k][1])) {
      throw InputError("point " + std::to_string(k) + " of the silhouette is not finite");
    }
    if (k > 0 && !(s.points[k][0] > s.points[k - 1][0])) {
      throw InputError("the silhouette's u must increase strictly (the outline is a function of u): point " +
                       std::to_string(k) + " has u = " + format_number(s.points[k][0]) + " after " +
                       format_number(s.points[k - 1][0]));
    }
  }
}

std::vector<std::pair<int, Eigen::Vector3d>> apply_silhouette(const MatrixX3i& F, const std::vector<int>& faces,
                                                              const MatrixX3d& positions, const Silhouette& s) {
  check_silhouette(s);
  const SilhouetteAxes axes = silhouette_axes(s.view);
  if (faces.empty()) throw InputError("the handle's surface has no triangles to reshape");
  std::vector<int> vertices;
  for (int f : faces) {
    if (f < 0 || f >= F.rows()) throw InputError("the handle's surface names triangle " + std::to_string(f) + " of " + std::to_string(F.rows()));
    for (int c = 0; c < 3; ++c) {
      const int v = F(f, c);
      if (v < 0 || v >= positions.rows()) {
        throw InputError("the handle's surface names vertex " + std::to_string(v) + " of " + std::to_string(positions.rows()));
      }
      vertices.push_back(v);
    }
  }
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());

  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int v : vertices) {
    lo = lo.cwiseMin(positions.row(v).transpose());
    hi = hi.cwiseMax(positions.row(v).transpose());
  }
  const double u_min = lo(axes.u), length = hi(axes.u) - lo(axes.u);
  const double size = (hi - lo).norm();
  if (!(length > 1e-6 * size) || !(size > 0.0)) {
    throw InputError("the handle's surface has no extent along " + std::string(axis_name(axes.u)) + " in the " + s.view +
                     " view (it is seen edge-on: extent " + format_number(length) + " of its size " + format_number(size) +
                     "); draw the silhouette in another view");
  }

  // The exact outline at every vertex's u; elsewhere (the polyline's ends, in model space) the
  // exact one, or across a gap between pieces the interpolation of the vertices' around it.
  const Outline outline(F, faces, positions, axes);
  std::map<double, Bounds> at_vertex;
  for (int v : vertices) {
    const double u = positions(v, axes.u);
    if (at_vertex.count(u) == 0) at_vertex[u] = outline.at(u);
  }
  auto bounds_at = [&](double u) {
    Bounds b = outline.at(u);
    if (!b.empty()) return b;
    auto above = at_vertex.lower_bound(u);
    if (above == at_vertex.end()) return std::prev(above)->second;
    if (above == at_vertex.begin()) return above->second;
    auto below = std::prev(above);
    const double t = (u - below->first) / (above->first - below->first);
    Bounds out;
    out.lo = below->second.lo + t * (above->second.lo - below->second.lo);
    out.hi = below->second.hi + t * (above->second.hi - below->second.hi);
    return out;
  };
  const bool upper = s.outline == "upper";
  auto moving = [&](const Bounds& b) { return upper ? b.hi : b.lo; };

  std::vector<double> pu, pv;
  for (const auto& p : s.points) {
    pu.push_back(p[0]);
    pv.push_back(p[1]);
  }
  // Δ(u): the offset of the moving boundary at u.
  std::vector<double> end_offset;  // model space: at the polyline's ends
  if (s.space == "model") {
    end_offset = {pv.front() - moving(bounds_at(pu.front())), pv.back() - moving(bounds_at(pu.back()))};
  }
  auto offset = [&](double u, const Bounds& b) {
    if (s.space == "handle") return length * interpolate(pu, pv, (u - u_min) / length);
    if (u <= pu.front()) return end_offset[0];
    if (u >= pu.back()) return end_offset[1];
    return interpolate(pu, pv, u) - moving(b);
  };

  std::vector<std::pair<int, Eigen::Vector3d>> out;
  out.reserve(vertices.size());
  for (int v : vertices) {
    const Eigen::Vector3d p = positions.row(v).transpose();
    const double u = p(axes.u);
    const Bounds& b = at_vertex.at(u);
    double weight = 1.0;
    const double span = b.hi - b.lo;
    if (s.far_side == "stay" && span > 1e-9 * size) {
      weight = std::clamp(upper ? (p(axes.v) - b.lo) / span : (b.hi - p(axes.v)) / span, 0.0, 1.0);
    }
    Eigen::Vector3d q = p;
    q(axes.v) += weight * offset(u, b);
    out.emplace_back(v, q);
  }
  return out;
}

}  // namespace cohandle
