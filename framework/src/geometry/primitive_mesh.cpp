#include "cohandle/geometry/primitive_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>

namespace cohandle {

namespace {

void push_face(std::vector<std::array<int, 3>>& faces, std::vector<int>& parts, int a, int b, int c, int part) {
  faces.push_back({a, b, c});
  parts.push_back(part);
}

PrimitiveMesh assemble(const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<int, 3>>& faces,
                       std::vector<int> parts) {
  PrimitiveMesh out;
  out.mesh.V.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (std::size_t i = 0; i < vertices.size(); ++i) out.mesh.V.row(static_cast<Eigen::Index>(i)) = vertices[i].transpose();
  out.mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    out.mesh.F.row(static_cast<Eigen::Index>(i)) << faces[i][0], faces[i][1], faces[i][2];
  }
  out.face_part = std::move(parts);
  return out;
}

// Builds the orthonormal pair (u, v) with u × v = axis.
std::pair<Eigen::Vector3d, Eigen::Vector3d> transverse_frame(const Eigen::Vector3d& axis) {
  // Start from the world axis least aligned with `axis` so that the pair is well conditioned
  // and depends only on the axis.
  int k = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(axis[i]) < std::abs(axis[k])) k = i;
  }
  Eigen::Vector3d u = axis.cross(Eigen::Vector3d::Unit(k)).normalized();
  Eigen::Vector3d v = axis.cross(u);
  return {u, v};
}

}  // namespace

PrimitiveMesh box_mesh(const OrientedBox& box) {
  std::vector<Eigen::Vector3d> corners(8);
  // Corner c has local sign +1 along axis k when bit k of c is set.
  for (int c = 0; c < 8; ++c) {
    Eigen::Vector3d local;
    for (int k = 0; k < 3; ++k) local[k] = ((c >> k) & 1) ? box.half_extents[k] : -box.half_extents[k];
    corners[static_cast<std::size_t>(c)] = box.center + box.axes * local;
  }
  std::vector<std::array<int, 3>> faces;
  std::vector<int> parts;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const int k = (i + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      // e_j × e_k = e_i, so going (-,-), (+,-), (+,+), (-,+) in (j, k) is counter-clockwise
      // seen from +e_i; the -e_i face goes the other way.
      auto corner = [&](int sj, int sk) {
        return ((side == 0 ? 1 : 0) << i) | (sj << j) | (sk << k);
      };
      std::array<int, 4> quad = {corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)};
      if (side == 1) std::swap(quad[1], quad[3]);
      push_face(faces, parts, quad[0], quad[1], quad[2], 2 * i + side);
      push_face(faces, parts, quad[0], quad[2], quad[3], 2 * i + side);
    }
  }
  return assemble(corners, faces, std::move(parts));
}

PrimitiveMesh cylinder_mesh(const Cylinder& cylinder, int segments) {
  if (segments < 3) throw std::invalid_argument("a cylinder mesh needs >= 3 segments, got " + std::to_string(segments));
  auto [u, v] = transverse_frame(cylinder.axis);
  const Eigen::Vector3d top = cylinder.center + 0.5 * cylinder.length * cylinder.axis;
  const Eigen::Vector3d bottom = cylinder.center - 0.5 * cylinder.length * cylinder.axis;
  const double pi = std::acos(-1.0);
  std::vector<Eigen::Vector3d> vertices;
  // 0..n-1 top rim, n..2n-1 bottom rim, 2n top centre, 2n+1 bottom centre.
  for (int ring = 0; ring < 2; ++ring) {
    for (int s = 0; s < segments; ++s) {
      const double theta = 2.0 * pi * s / segments;
      Eigen::Vector3d radial = std::cos(theta) * u + std::sin(theta) * v;
      vertices.push_back((ring == 0 ? top : bottom) + cylinder.radius * radial);
    }
  }
  vertices.push_back(top);
  vertices.push_back(bottom);
  const int n = segments;
  std::vector<std::array<int, 3>> faces;
  std::vector<int> parts;
  // θ grows counter-clockwise seen from +axis (u × v = axis).
  for (int s = 0; s < n; ++s) push_face(faces, parts, 2 * n, s, (s + 1) % n, 0);
  for (int s = 0; s < n; ++s) push_face(faces, parts, 2 * n + 1, n + (s + 1) % n, n + s, 1);
  for (int s = 0; s < n; ++s) {
    const int t0 = s;
    const int t1 = (s + 1) % n;
    const int b0 = n + s;
    const int b1 = n + (s + 1) % n;
    push_face(faces, parts, b0, b1, t1, 2);
    push_face(faces, parts, b0, t1, t0, 2);
  }
  return assemble(vertices, faces, std::move(parts));
}

PrimitiveMesh sphere_mesh(const Sphere& sphere, int subdivisions) {
  if (subdivisions < 0 || subdivisions > 7) {
    throw std::invalid_argument("sphere subdivisions must be in [0, 7], got " + std::to_string(subdivisions));
  }
  const double phi = 0.5 * (1.0 + std::sqrt(5.0));
  std::vector<Eigen::Vector3d> unit = {
      {-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0}, {0, -1, phi}, {0, 1, phi},
      {0, -1, -phi}, {0, 1, -phi}, {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  for (Eigen::Vector3d& p : unit) p.normalize();
  std::vector<std::array<int, 3>> faces = {
      {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6},
      {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10},
      {8, 6, 7}, {9, 8, 1}};
  // The icosahedron is convex around the origin: a face is outward when its normal points
  // away from the origin. Checking here keeps the orientation independent of the table.
  for (std::array<int, 3>& f : faces) {
    const Eigen::Vector3d& a = unit[static_cast<std::size_t>(f[0])];
    const Eigen::Vector3d& b = unit[static_cast<std::size_t>(f[1])];
    const Eigen::Vector3d& c = unit[static_cast<std::size_t>(f[2])];
    if ((b - a).cross(c - a).dot(a + b + c) < 0.0) std::swap(f[1], f[2]);
  }
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<int, int>, int> midpoints;
    auto midpoint = [&](int a, int b) {
      std::pair<int, int> key = a < b ? std::make_pair(a, b) : std::make_pair(b, a);
      auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      unit.push_back((unit[static_cast<std::size_t>(a)] + unit[static_cast<std::size_t>(b)]).normalized());
      const int index = static_cast<int>(unit.size()) - 1;
      midpoints.emplace(key, index);
      return index;
    };
    std::vector<std::array<int, 3>> finer;
    finer.reserve(faces.size() * 4);
    for (const std::array<int, 3>& f : faces) {
      const int ab = midpoint(f[0], f[1]);
      const int bc = midpoint(f[1], f[2]);
      const int ca = midpoint(f[2], f[0]);
      finer.push_back({f[0], ab, ca});
      finer.push_back({f[1], bc, ab});
      finer.push_back({f[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    faces = std::move(finer);
  }
  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(unit.size());
  for (const Eigen::Vector3d& p : unit) vertices.push_back(sphere.center + sphere.radius * p);
  return assemble(vertices, faces, std::vector<int>(faces.size(), 0));
}

PrimitiveMesh primitive_mesh(const Primitive& primitive, int cylinder_segments, int sphere_subdivisions) {
  switch (primitive.kind) {
    case PrimitiveKind::Box: return box_mesh(primitive.box);
    case PrimitiveKind::Cylinder: return cylinder_mesh(primitive.cylinder, cylinder_segments);
    case PrimitiveKind::Sphere: return sphere_mesh(primitive.sphere, sphere_subdivisions);
  }
  return box_mesh(primitive.box);
}

int primitive_part_count(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::Box: return 6;
    case PrimitiveKind::Cylinder: return 3;
    case PrimitiveKind::Sphere: return 1;
  }
  return 1;
}

int nearest_primitive_part(const Primitive& primitive, const Eigen::Vector3d& p) {
  switch (primitive.kind) {
    case PrimitiveKind::Box: {
      const OrientedBox& b = primitive.box;
      Eigen::Vector3d q = b.axes.transpose() * (p - b.center);
      int best = 0;
      double best_d2 = std::numeric_limits<double>::infinity();
      for (int part = 0; part < 6; ++part) {
        const int i = part / 2;
        const double plane = part % 2 == 0 ? b.half_extents[i] : -b.half_extents[i];
        double d2 = (q[i] - plane) * (q[i] - plane);
        for (int j = 0; j < 3; ++j) {
          if (j == i) continue;
          const double excess = std::max(std::abs(q[j]) - b.half_extents[j], 0.0);
          d2 += excess * excess;
        }
        if (d2 < best_d2) {
          best_d2 = d2;
          best = part;
        }
      }
      return best;
    }
    case PrimitiveKind::Cylinder: {
      const Cylinder& c = primitive.cylinder;
      Eigen::Vector3d v = p - c.center;
      const double t = v.dot(c.axis);
      const double rho = (v - t * c.axis).norm();
      const double half = 0.5 * c.length;
      const double outside_disk = std::max(rho - c.radius, 0.0);
      const double top = (t - half) * (t - half) + outside_disk * outside_disk;
      const double bottom = (t + half) * (t + half) + outside_disk * outside_disk;
      const double beyond = std::max(std::abs(t) - half, 0.0);
      const double side = (rho - c.radius) * (rho - c.radius) + beyond * beyond;
      if (top <= bottom && top <= side) return 0;
      if (bottom <= side) return 1;
      return 2;
    }
    case PrimitiveKind::Sphere: return 0;
  }
  return 0;
}

Eigen::Vector3d primitive_part_normal(const Primitive& primitive, int part) {
  if (primitive.kind == PrimitiveKind::Box && part >= 0 && part < 6) {
    Eigen::Vector3d axis = primitive.box.axes.col(part / 2);
    return part % 2 == 0 ? axis : Eigen::Vector3d(-axis);
  }
  if (primitive.kind == PrimitiveKind::Cylinder && (part == 0 || part == 1)) {
    return part == 0 ? primitive.cylinder.axis : Eigen::Vector3d(-primitive.cylinder.axis);
  }
  throw std::invalid_argument("part " + std::to_string(part) + " of a " + to_string(primitive.kind) +
                              " is not a planar part");
}

}  // namespace cohandle
