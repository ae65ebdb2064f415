#pragma once
// Car-like abstractions built in code for the seed, feature and clusterer tests: a box "body"
// with six planar surfaces and cylinder wheels with two caps and a radial surface each, sizes
// varying a little from shape to shape.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/collection.h"
#include "cohandle/model/segmentation.h"

namespace cohandle::test {

inline const std::vector<std::string>& fixture_segment_names() {
  static const std::vector<std::string> names = {"body", "wheel-front-left", "wheel-front-right", "wheel-rear-left",
                                                 "wheel-rear-right"};
  return names;
}

/// Fills area, normal (area-weighted mean outward normal), centroid and samples of `s` from its
/// faces of `volume`, flipping any face whose winding disagrees with `outward(centre)`.
template <class Outward>
inline void finish_surface(Mesh& volume, Surface& s, Outward outward) {
  s.area = 0.0;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero(), centroid = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> samples;
  for (int f : s.faces) {
    Eigen::Vector3d a = volume.V.row(volume.F(f, 0)).transpose(), b = volume.V.row(volume.F(f, 1)).transpose(),
                    c = volume.V.row(volume.F(f, 2)).transpose();
    Eigen::Vector3d m = (b - a).cross(c - a);
    const Eigen::Vector3d centre = (a + b + c) / 3.0;
    if (m.dot(outward(centre)) < 0.0) {
      std::swap(volume.F(f, 1), volume.F(f, 2));
      std::swap(b, c);
      m = -m;
    }
    s.area += 0.5 * m.norm();
    weighted += 0.5 * m;
    centroid += 0.5 * m.norm() * centre;
    for (int i = 0; i <= 3; ++i) {
      for (int j = 0; i + j <= 3; ++j) samples.push_back(a + (b - a) * (i / 3.0) + (c - a) * (j / 3.0));
    }
  }
  s.normal = weighted / s.area;
  s.centroid = centroid / s.area;
  s.samples.resize(static_cast<Eigen::Index>(samples.size()), 3);
  for (std::size_t i = 0; i < samples.size(); ++i) s.samples.row(static_cast<Eigen::Index>(i)) = samples[i].transpose();
}

/// An axis-aligned box from `lo` to `hi`: surfaces "<name>:-x", "+x", "-y", "+y", "-z", "+z".
inline SegmentAbstraction box_segment(int segment, const std::string& name, const Eigen::Vector3d& lo,
                                      const Eigen::Vector3d& hi) {
  SegmentAbstraction seg;
  seg.segment = segment;
  seg.coverage = 1.0;
  seg.volume.V.resize(8, 3);
  for (int v = 0; v < 8; ++v) {
    for (int k = 0; k < 3; ++k) seg.volume.V(v, k) = ((v >> k) & 1) ? hi[k] : lo[k];
  }
  seg.volume.F.resize(12, 3);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  int face = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int b = (axis + 1) % 3, c = (axis + 2) % 3;
      auto vert = [&](int ub, int uc) { return (side << axis) | (ub << b) | (uc << c); };
      const int q[4] = {vert(0, 0), vert(1, 0), vert(1, 1), vert(0, 1)};
      Surface s;
      s.name = name + ":" + (side ? "+" : "-") + std::string(1, "xyz"[axis]);
      s.segment = segment;
      s.family = SurfaceFamily::Plane;
      s.primitive = "box";
      seg.volume.F.row(face) << q[0], q[1], q[2];
      seg.volume.F.row(face + 1) << q[0], q[2], q[3];
      s.faces = {face, face + 1};
      face += 2;
      Eigen::Vector3d out = Eigen::Vector3d::Zero();
      out[axis] = side ? 1.0 : -1.0;
      finish_surface(seg.volume, s, [out](const Eigen::Vector3d&) { return out; });
      seg.surfaces.push_back(std::move(s));
    }
  }
  (void)centre;
  return seg;
}

/// A cylinder with its axis along world axis `axis` (default y): surfaces "<name>:-<axis>",
/// "<name>:+<axis>" (caps, triangle fans) and "<name>:radial".
inline SegmentAbstraction cylinder_segment(int segment, const std::string& name, const Eigen::Vector3d& centre,
                                           double radius, double width, int sides = 16, int axis = 1) {
  SegmentAbstraction seg;
  seg.segment = segment;
  seg.coverage = 1.0;
  const int m = sides;
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  seg.volume.V.resize(2 * m + 2, 3);
  for (int ring = 0; ring < 2; ++ring) {
    Eigen::Vector3d p = centre;
    p[axis] += (ring ? 0.5 : -0.5) * width;
    for (int i = 0; i < m; ++i) {
      const double t = 2.0 * M_PI * i / m;
      Eigen::Vector3d q = p;
      q[b] += radius * std::cos(t);
      q[c] += radius * std::sin(t);
      seg.volume.V.row(ring * m + i) = q.transpose();
    }
    seg.volume.V.row(2 * m + ring) = p.transpose();
  }
  seg.volume.F.resize(4 * m, 3);
  int face = 0;
  for (int ring = 0; ring < 2; ++ring) {
    Surface s;
    s.name = name + ":" + (ring ? "+" : "-") + std::string(1, "xyz"[axis]);
    s.segment = segment;
    s.family = SurfaceFamily::Plane;
    s.primitive = "cylinder";
    for (int i = 0; i < m; ++i) {
      seg.volume.F.row(face) << 2 * m + ring, ring * m + i, ring * m + (i + 1) % m;
      s.faces.push_back(face++);
    }
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    out[axis] = ring ? 1.0 : -1.0;
    finish_surface(seg.volume, s, [out](const Eigen::Vector3d&) { return out; });
    seg.surfaces.push_back(std::move(s));
  }
  Surface radial;
  radial.name = name + ":radial";
  radial.segment = segment;
  radial.family = SurfaceFamily::Cylinder;
  radial.primitive = "cylinder";
  for (int i = 0; i < m; ++i) {
    const int i0 = i, i1 = (i + 1) % m;
    seg.volume.F.row(face) << i0, i1, m + i1;
    radial.faces.push_back(face++);
    seg.volume.F.row(face) << i0, m + i1, m + i0;
    radial.faces.push_back(face++);
  }
  finish_surface(seg.volume, radial, [centre, axis](const Eigen::Vector3d& p) {
    Eigen::Vector3d r = p - centre;
    r[axis] = 0.0;
    return r;
  });
  seg.surfaces.push_back(std::move(radial));
  return seg;
}

/// `shapes` car-like abstractions: a body and `wheels` (<= 4) wheels; every dimension varies by
/// up to +-`variation` (relative) from shape to shape, deterministically.
inline std::vector<Abstraction> car_abstractions(int shapes, int wheels = 4, double variation = 0.08) {
  std::vector<Abstraction> out;
  const auto& names = fixture_segment_names();
  for (int s = 0; s < shapes; ++s) {
    auto vary = [&](int k) { return 1.0 + variation * std::sin(1.7 * s + 2.3 * k + 0.5); };
    Abstraction a;
    a.shape_id = "car-" + std::to_string(s);
    const Eigen::Vector3d half(0.4 * vary(0), 0.2 * vary(1), 0.12 * vary(2));
    a.segments.push_back(box_segment(0, names[0], Eigen::Vector3d(-half.x(), -half.y(), -0.1), Eigen::Vector3d(half.x(), half.y(), -0.1 + 2 * half.z())));
    const double radius = 0.08 * vary(3), width = 0.06 * vary(4), base = 0.28 * vary(5);
    const double xs[4] = {base, base, -base, -base}, ys[4] = {half.y(), -half.y(), half.y(), -half.y()};
    for (int w = 0; w < wheels && w < 4; ++w) {
      a.segments.push_back(cylinder_segment(w + 1, names[static_cast<std::size_t>(w + 1)],
                                            Eigen::Vector3d(xs[w], ys[w], -0.1), radius, width));
    }
    out.push_back(std::move(a));
  }
  return out;
}

/// A collection and segmentation matching `abstractions` (shapes carry no meshes: the seed and
/// feature code reads only the abstractions).
inline Collection fixture_collection(const std::vector<Abstraction>& abstractions) {
  Collection c;
  c.category = "cars";
  for (const Abstraction& a : abstractions) {
    Shape shape;
    shape.id = a.shape_id;
    shape.source = "generated:fixture";
    c.shapes.push_back(shape);
  }
  return c;
}

inline Segmentation fixture_segmentation(const std::vector<Abstraction>& abstractions) {
  Segmentation s;
  s.segment_names = fixture_segment_names();
  for (const Abstraction& a : abstractions) s.shapes.push_back({a.shape_id, {}});
  return s;
}

/// The name of the surface `r` refers to.
inline const std::string& surface_name(const std::vector<Abstraction>& abstractions, const SurfaceRef& r) {
  return abstractions[static_cast<std::size_t>(r.shape)]
      .segments[static_cast<std::size_t>(r.segment)]
      .surfaces[static_cast<std::size_t>(r.surface)]
      .name;
}

}  // namespace cohandle::test

namespace cohandle::test {

/// Crude abstractions of a labelled collection: every part (label) of every shape becomes the
/// box of its bounding box, except parts named "wheel*", which become the cylinder inscribed in
/// it along its shortest side; segment ids are shared by label name across the collection.
inline std::vector<Abstraction> part_box_abstractions(const Collection& collection, Segmentation* segmentation) {
  std::vector<std::string> names;
  for (const Shape& s : collection.shapes) names.insert(names.end(), s.mesh.labels.begin(), s.mesh.labels.end());
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  segmentation->segment_names = names;
  segmentation->shapes.clear();
  std::vector<Abstraction> out;
  for (const Shape& s : collection.shapes) {
    Abstraction a;
    a.shape_id = s.id;
    ShapeSegmentation seg{s.id, std::vector<int>(s.mesh.labels.size())};
    for (std::size_t n = 0; n < names.size(); ++n) {
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
      bool any = false;
      for (std::size_t f = 0; f < s.mesh.labels.size(); ++f) {
        if (s.mesh.labels[f] != names[n]) continue;
        seg.face_segment[f] = static_cast<int>(n);
        for (int k = 0; k < 3; ++k) {
          lo = lo.cwiseMin(s.mesh.V.row(s.mesh.F(static_cast<Eigen::Index>(f), k)).transpose());
          hi = hi.cwiseMax(s.mesh.V.row(s.mesh.F(static_cast<Eigen::Index>(f), k)).transpose());
        }
        any = true;
      }
      if (!any) continue;
      if (names[n].rfind("wheel", 0) == 0) {
        const Eigen::Vector3d extent = hi - lo;
        Eigen::Index axis = 0;
        extent.minCoeff(&axis);
        const double radius = 0.25 * (extent.sum() - extent[axis]);
        a.segments.push_back(cylinder_segment(static_cast<int>(n), names[n], 0.5 * (lo + hi), radius, extent[axis], 16,
                                              static_cast<int>(axis)));
      } else {
        a.segments.push_back(box_segment(static_cast<int>(n), names[n], lo, hi));
      }
    }
    segmentation->shapes.push_back(std::move(seg));
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace cohandle::test
