#include "primitives.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace cohandle::generate_internal {

namespace {

constexpr double kPi = 3.14159265358979323846;

double signed_power(double x, double e) { return std::copysign(std::pow(std::abs(x), e), x); }

// cos and sin that are exactly 0 at multiples of pi/2: with exponents below 1 the rounding
// residue of cos(pi/2) would otherwise grow to a visible offset (1e-17^0.3 ~ 1e-5).
double snapped(double v) { return std::abs(v) < 1e-12 ? 0.0 : v; }
double cos_snapped(double t) { return snapped(std::cos(t)); }
double sin_snapped(double t) { return snapped(std::sin(t)); }

// Angles t in [t0, t1] that split the superellipse (a*cos^e t, b*sin^e t) into pieces of equal
// arc length; `count` pieces give count + 1 angles, both ends included.
std::vector<double> equal_arc_angles(double e, double a, double b, double t0, double t1, int count) {
  const int samples = 64 * count + 256;
  std::vector<double> length(samples + 1, 0.0);
  auto point = [&](double t) {
    return Eigen::Vector2d(a * signed_power(std::cos(t), e), b * signed_power(std::sin(t), e));
  };
  Eigen::Vector2d previous = point(t0);
  for (int s = 1; s <= samples; ++s) {
    const Eigen::Vector2d p = point(t0 + (t1 - t0) * s / samples);
    length[s] = length[s - 1] + (p - previous).norm();
    previous = p;
  }
  std::vector<double> angles(count + 1);
  int s = 0;
  for (int k = 0; k <= count; ++k) {
    const double target = length[samples] * k / count;
    while (s < samples - 1 && length[s + 1] < target) ++s;
    const double span = length[s + 1] - length[s];
    const double w = span > 0.0 ? std::clamp((target - length[s]) / span, 0.0, 1.0) : 0.0;
    angles[k] = t0 + (t1 - t0) * (s + w) / samples;
  }
  angles.front() = t0;
  angles.back() = t1;
  return angles;
}

int dominant_axis_surface(const Eigen::Vector3d& q, const AxisSurfaces& s) {
  Eigen::Index axis = 0;
  q.cwiseAbs().maxCoeff(&axis);
  if (axis == 0) return q.x() >= 0 ? s.plus_x : s.minus_x;
  if (axis == 1) return q.y() >= 0 ? s.plus_y : s.minus_y;
  return q.z() >= 0 ? s.plus_z : s.minus_z;
}

}  // namespace

int resolution(double density, int base, int minimum) {
  // The 1.15 calibrates density 1 to about 2k vertices a model.
  return std::max(minimum, static_cast<int>(std::lround(1.15 * base * std::sqrt(density))));
}

std::array<Eigen::Vector3d, 2> perpendicular_frame(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d helper = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = axis.cross(helper).normalized();
  return {u, axis.cross(u)};
}

void add_superellipsoid(MeshAssembler& mesh, const Eigen::Vector3d& centre, const Eigen::Vector3d& semi,
                        double e_vertical, double e_horizontal, int latitudes, int longitudes,
                        const AxisSurfaces& surfaces) {
  // Whole quadrants (and halves) are sampled separately so that the extreme points lie on the
  // mesh (its box is the superellipsoid's) and the tessellation is mirror-symmetric.
  latitudes = 2 * ((latitudes + 1) / 2);
  longitudes = 4 * ((longitudes + 3) / 4);
  const double horizontal = std::max(semi.x(), semi.z());
  std::vector<double> lat = equal_arc_angles(e_vertical, horizontal, semi.y(), -kPi / 2, 0.0, latitudes / 2);
  for (double t : equal_arc_angles(e_vertical, horizontal, semi.y(), 0.0, kPi / 2, latitudes / 2)) {
    if (t > 0.0) lat.push_back(t);
  }
  std::vector<double> lon;
  for (int quadrant = 0; quadrant < 4; ++quadrant) {
    const double t0 = quadrant * kPi / 2;
    const std::vector<double> part =
        equal_arc_angles(e_horizontal, semi.x(), semi.z(), t0, t0 + kPi / 2, longitudes / 4);
    lon.insert(lon.end(), part.begin(), part.end() - 1);
  }
  std::vector<Ring> rings;
  for (int i = 1; i < latitudes; ++i) {
    const double h = signed_power(cos_snapped(lat[i]), e_vertical);
    const double y = semi.y() * signed_power(sin_snapped(lat[i]), e_vertical);
    Ring ring(longitudes);
    for (int j = 0; j < longitudes; ++j) {
      ring[j] = centre + Eigen::Vector3d(semi.x() * h * signed_power(cos_snapped(lon[j]), e_horizontal), y,
                                         semi.z() * h * signed_power(sin_snapped(lon[j]), e_horizontal));
    }
    rings.push_back(std::move(ring));
  }
  const Eigen::Vector3d scale = semi.cwiseInverse();
  mesh.add_grid(rings, false, GridEnd::at_pole(centre - Eigen::Vector3d(0, semi.y(), 0)),
                GridEnd::at_pole(centre + Eigen::Vector3d(0, semi.y(), 0)),
                [&](GridRegion, int, int, const Eigen::Vector3d& c) {
                  return dominant_axis_surface((c - centre).cwiseProduct(scale), surfaces);
                });
}

void add_cylinder(MeshAssembler& mesh, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double radius, int around,
                  int along, int cap_rings, int side, int cap0, int cap1) {
  const Eigen::Vector3d axis = (p1 - p0).normalized();
  const auto [u, v] = perpendicular_frame(axis);
  std::vector<Ring> rings(along + 1, Ring(around));
  for (int i = 0; i <= along; ++i) {
    const Eigen::Vector3d c = p0 + (p1 - p0) * (static_cast<double>(i) / along);
    for (int j = 0; j < around; ++j) {
      const double a = 2 * kPi * j / around;
      rings[i][j] = c + radius * (std::cos(a) * u + std::sin(a) * v);
    }
  }
  mesh.add_grid(rings, false, GridEnd::flat_cap(cap_rings), GridEnd::flat_cap(cap_rings),
                [&](GridRegion region, int, int, const Eigen::Vector3d&) {
                  return region == GridRegion::Side ? side : region == GridRegion::Start ? cap0 : cap1;
                });
}

void add_torus(MeshAssembler& mesh, const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double major,
               double minor, int around_major, int around_minor, int surface) {
  const Eigen::Vector3d n = axis.normalized();
  const auto [u, v] = perpendicular_frame(n);
  std::vector<Ring> rings(around_major, Ring(around_minor));
  for (int i = 0; i < around_major; ++i) {
    const double a = 2 * kPi * i / around_major;
    const Eigen::Vector3d radial = std::cos(a) * u + std::sin(a) * v;
    for (int j = 0; j < around_minor; ++j) {
      const double b = 2 * kPi * j / around_minor;
      rings[i][j] = centre + (major + minor * std::cos(b)) * radial + minor * std::sin(b) * n;
    }
  }
  mesh.add_grid(rings, true, GridEnd(), GridEnd(),
                [&](GridRegion, int, int, const Eigen::Vector3d&) { return surface; });
}

void add_arch(MeshAssembler& mesh, const Eigen::Vector3d& centre, double r_inner, double r_outer, double x0, double x1,
              int arc, int radial, int across, const ArchSurfaces& surfaces) {
  // Cross-section: rectangle (r, x) walked inner edge -> side x1 -> outer edge -> side x0.
  struct Corner {
    double r, x;
  };
  std::vector<Corner> section;
  std::vector<int> side_of;
  auto edge = [&](Corner from, Corner to, int count, int side) {
    for (int k = 0; k < count; ++k) {
      const double t = static_cast<double>(k) / count;
      section.push_back({from.r + t * (to.r - from.r), from.x + t * (to.x - from.x)});
      side_of.push_back(side);
    }
  };
  edge({r_inner, x0}, {r_inner, x1}, across, surfaces.inner);
  edge({r_inner, x1}, {r_outer, x1}, radial, surfaces.side_x1);
  edge({r_outer, x1}, {r_outer, x0}, across, surfaces.outer);
  edge({r_outer, x0}, {r_inner, x0}, radial, surfaces.side_x0);
  std::vector<Ring> rings(arc + 1, Ring(section.size()));
  for (int i = 0; i <= arc; ++i) {
    const double a = kPi * i / arc;
    for (std::size_t j = 0; j < section.size(); ++j) {
      rings[i][j] = centre + Eigen::Vector3d(section[j].x, section[j].r * std::sin(a), section[j].r * std::cos(a));
    }
  }
  mesh.add_grid(rings, false, GridEnd::flat_cap(0), GridEnd::flat_cap(0),
                [&](GridRegion region, int, int around, const Eigen::Vector3d&) {
                  return region == GridRegion::Side ? side_of[around] : surfaces.ends;
                });
}

void add_airfoil_slab(MeshAssembler& mesh, const SlabShape& shape, int chordwise, int spanwise,
                      const SlabSurfaces& surfaces) {
  // Cosine spacing concentrates stations at the leading edge, where the profile bends most.
  std::vector<double> station(chordwise + 1);
  for (int k = 0; k <= chordwise; ++k) station[k] = 0.5 * (1.0 - std::cos(kPi * k / chordwise));
  auto half_thickness = [&](double x) {
    return 5.0 * shape.thickness *
           (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x - 0.1036 * x * x * x * x);
  };
  // Ring: leading edge, upper side to the trailing edge, lower side back.
  std::vector<Eigen::Vector2d> profile;
  std::vector<int> upper_side;
  for (int k = 0; k <= chordwise; ++k) {
    profile.emplace_back(station[k], half_thickness(station[k]));
    upper_side.push_back(k < chordwise ? 1 : 0);
  }
  for (int k = chordwise - 1; k >= 1; --k) {
    profile.emplace_back(station[k], -half_thickness(station[k]));
    upper_side.push_back(0);
  }
  std::vector<Ring> rings(spanwise + 1, Ring(profile.size()));
  for (int i = 0; i <= spanwise; ++i) {
    const double s = static_cast<double>(i) / spanwise;
    const double chord = shape.root_chord + s * (shape.tip_chord - shape.root_chord);
    const Eigen::Vector3d le = shape.root_le + s * (shape.span * shape.span_dir + shape.sweep * shape.chord_dir +
                                                    shape.rise * shape.thick_dir);
    for (std::size_t j = 0; j < profile.size(); ++j) {
      rings[i][j] = le + chord * (profile[j].x() * shape.chord_dir + profile[j].y() * shape.thick_dir);
    }
  }
  mesh.add_grid(rings, false, GridEnd::flat_cap(1), GridEnd::flat_cap(1),
                [&](GridRegion region, int, int around, const Eigen::Vector3d&) {
                  if (region == GridRegion::Start) return surfaces.root;
                  if (region == GridRegion::Finish) return surfaces.tip;
                  return upper_side[around] ? surfaces.upper : surfaces.lower;
                });
}

}  // namespace cohandle::generate_internal
