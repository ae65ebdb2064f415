#pragma once
// Collections built in code for the learn tests: cars made of a "body" box (6 planar surfaces)
// and four "wheel-*" cylinders (2 caps + radial) whose radii vary across shapes, the front
// wheels' radii coupled (r_front_right = r_front_left + small noise).
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "cohandle/learn/learn_handles.h"

namespace learn_test {

using cohandle::MatrixX3d;
using cohandle::Mesh;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

// A closed triangle mesh with named groups of faces.
struct Part {
  Mesh mesh;
  std::vector<std::string> tags;
  std::vector<std::vector<int>> groups;
  std::string primitive;
};

inline int add_vertex(Mesh& m, const Vector3d& p) {
  const Eigen::Index n = m.V.rows();
  m.V.conservativeResize(n + 1, 3);
  m.V.row(n) = p.transpose();
  return static_cast<int>(n);
}

inline int add_face(Mesh& m, int a, int b, int c) {
  const Eigen::Index n = m.F.rows();
  m.F.conservativeResize(n + 1, 3);
  m.F.row(n) << a, b, c;
  return static_cast<int>(n);
}

// Box with each face a grid of cells x cells quads (faces share no vertices between sides,
// which keeps the construction short; the volume is still closed geometrically).
inline Part make_box(const Vector3d& center, const Vector3d& half, int cells = 3) {
  Part part;
  part.primitive = "box";
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {+1, -1}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      std::vector<std::vector<int>> id(cells + 1, std::vector<int>(cells + 1));
      for (int i = 0; i <= cells; ++i) {
        for (int j = 0; j <= cells; ++j) {
          Vector3d p = center;
          p(axis) += sign * half(axis);
          p(u) += half(u) * (2.0 * i / cells - 1.0);
          p(v) += half(v) * (2.0 * j / cells - 1.0);
          id[i][j] = add_vertex(part.mesh, p);
        }
      }
      std::vector<int> group;
      for (int i = 0; i < cells; ++i) {
        for (int j = 0; j < cells; ++j) {
          // (u, v, axis) is right-handed: counter-clockwise seen from +axis.
          if (sign > 0) {
            group.push_back(add_face(part.mesh, id[i][j], id[i + 1][j], id[i + 1][j + 1]));
            group.push_back(add_face(part.mesh, id[i][j], id[i + 1][j + 1], id[i][j + 1]));
          } else {
            group.push_back(add_face(part.mesh, id[i][j], id[i + 1][j + 1], id[i + 1][j]));
            group.push_back(add_face(part.mesh, id[i][j], id[i][j + 1], id[i + 1][j + 1]));
          }
        }
      }
      part.tags.push_back(std::string(sign > 0 ? "+" : "-") + "xyz"[axis]);
      part.groups.push_back(group);
    }
  }
  return part;
}

// Cylinder along y: tags "radial", "+y", "-y".
inline Part make_wheel(const Vector3d& center, double radius, double half_width, int segments = 24) {
  Part part;
  part.primitive = "cylinder";
  std::vector<int> ring[2];
  for (int side = 0; side < 2; ++side) {
    for (int k = 0; k < segments; ++k) {
      const double a = 2 * kPi * k / segments;
      ring[side].push_back(add_vertex(
          part.mesh, center + Vector3d(radius * std::cos(a), side == 0 ? -half_width : half_width, radius * std::sin(a))));
    }
  }
  const int c0 = add_vertex(part.mesh, center - Vector3d(0, half_width, 0));
  const int c1 = add_vertex(part.mesh, center + Vector3d(0, half_width, 0));
  std::vector<int> radial, plus, minus;
  for (int k = 0; k < segments; ++k) {
    const int k1 = (k + 1) % segments;
    radial.push_back(add_face(part.mesh, ring[0][k], ring[1][k], ring[1][k1]));
    radial.push_back(add_face(part.mesh, ring[0][k], ring[1][k1], ring[0][k1]));
    minus.push_back(add_face(part.mesh, c0, ring[0][k], ring[0][k1]));
    plus.push_back(add_face(part.mesh, c1, ring[1][k1], ring[1][k]));
  }
  part.tags = {"radial", "+y", "-y"};
  part.groups = {radial, plus, minus};
  return part;
}

inline Vector3d face_normal(const Mesh& m, int f) {
  const Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
  return (b - a).cross(c - a);  // length = 2 * area
}

// A surface of `part` as an abstractor would hand it over, `offset` the part's first face in
// the shape mesh.
inline cohandle::Surface make_surface(const Part& part, std::size_t group, int segment, const std::string& segment_name,
                                      int face_offset, std::mt19937& rng, int sample_count = 64) {
  cohandle::Surface s;
  s.name = segment_name + ":" + part.tags[group];
  s.segment = segment;
  s.faces = part.groups[group];
  s.primitive = part.primitive;
  for (int f : s.faces) s.support_faces.push_back(f + face_offset);
  std::vector<double> area;
  Vector3d normal = Vector3d::Zero();
  for (int f : s.faces) {
    const Vector3d n = face_normal(part.mesh, f);
    area.push_back(0.5 * n.norm());
    normal += n;
  }
  s.area = 0;
  for (double a : area) s.area += a;
  s.normal = normal.norm() > 0 ? Vector3d(normal.normalized()) : Vector3d::Zero();
  std::discrete_distribution<int> pick(area.begin(), area.end());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  s.samples.resize(sample_count, 3);
  for (int i = 0; i < sample_count; ++i) {
    const int f = s.faces[pick(rng)];
    double a = unit(rng), b = unit(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const Vector3d p0 = part.mesh.V.row(part.mesh.F(f, 0)), p1 = part.mesh.V.row(part.mesh.F(f, 1)),
                   p2 = part.mesh.V.row(part.mesh.F(f, 2));
    s.samples.row(i) = (p0 + a * (p1 - p0) + b * (p2 - p0)).transpose();
  }
  s.centroid = s.samples.colwise().mean().transpose();
  return s;
}

struct Car {
  double r_front_left = 0, r_front_right = 0, r_rear_left = 0, r_rear_right = 0;
};

struct Fixture {
  cohandle::Collection collection;
  cohandle::Segmentation segmentation;
  std::vector<cohandle::Abstraction> abstractions;
  cohandle::Clustering clustering;
  std::vector<Car> cars;
  std::map<std::string, int> cluster_of_name;
};

inline const std::vector<std::string>& segment_names() {
  static const std::vector<std::string> names{"body", "wheel-front-left", "wheel-front-right", "wheel-rear-left",
                                              "wheel-rear-right"};
  return names;
}

// `variation` scales every random change across shapes (0: identical shapes).
inline Fixture make_cars(int count, unsigned seed = 7, double variation = 1.0) {
  Fixture fx;
  fx.collection.category = "cars";
  fx.segmentation.segment_names = segment_names();
  fx.segmentation.symmetric_pairs = {{1, 2}, {3, 4}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < count; ++i) {
    Car car;
    car.r_front_left = 0.08 + variation * 0.03 * u(rng);
    car.r_front_right = car.r_front_left + variation * 0.001 * noise(rng);
    car.r_rear_left = 0.08 + variation * 0.03 * u(rng);
    car.r_rear_right = car.r_rear_left + variation * 0.03 * u(rng);
    fx.cars.push_back(car);
    const Vector3d body_half(0.4 + variation * 0.002 * noise(rng), 0.15, 0.1);
    std::vector<Part> parts{make_box(Vector3d::Zero(), body_half),
                            make_wheel({0.25, 0.18, -0.1}, car.r_front_left, 0.03),
                            make_wheel({0.25, -0.18, -0.1}, car.r_front_right, 0.03),
                            make_wheel({-0.25, 0.18, -0.1}, car.r_rear_left, 0.03),
                            make_wheel({-0.25, -0.18, -0.1}, car.r_rear_right, 0.03)};
    cohandle::Shape shape;
    shape.id = "car-" + std::to_string(i);
    shape.source = "test";
    cohandle::ShapeSegmentation seg_of_shape;
    seg_of_shape.shape_id = shape.id;
    cohandle::Abstraction abstraction;
    abstraction.shape_id = shape.id;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const int offset = static_cast<int>(shape.mesh.F.rows());
      const Eigen::Index v0 = shape.mesh.V.rows();
      shape.mesh.V.conservativeResize(v0 + parts[p].mesh.V.rows(), 3);
      shape.mesh.V.bottomRows(parts[p].mesh.V.rows()) = parts[p].mesh.V;
      shape.mesh.F.conservativeResize(offset + parts[p].mesh.F.rows(), 3);
      shape.mesh.F.bottomRows(parts[p].mesh.F.rows()) = parts[p].mesh.F.array() + static_cast<int>(v0);
      for (Eigen::Index f = 0; f < parts[p].mesh.F.rows(); ++f) seg_of_shape.face_segment.push_back(static_cast<int>(p));
      cohandle::SegmentAbstraction sa;
      sa.segment = static_cast<int>(p);
      sa.volume = parts[p].mesh;
      sa.coverage = 1.0;
      for (std::size_t g = 0; g < parts[p].groups.size(); ++g) {
        sa.surfaces.push_back(make_surface(parts[p], g, static_cast<int>(p), segment_names()[p], offset, rng));
      }
      abstraction.segments.push_back(sa);
    }
    fx.collection.shapes.push_back(shape);
    fx.segmentation.shapes.push_back(seg_of_shape);
    fx.abstractions.push_back(abstraction);
  }
  // Clusters group surfaces of the same name.
  for (std::size_t m = 0; m < fx.abstractions.size(); ++m) {
    for (std::size_t g = 0; g < fx.abstractions[m].segments.size(); ++g) {
      const auto& surfaces = fx.abstractions[m].segments[g].surfaces;
      for (std::size_t s = 0; s < surfaces.size(); ++s) {
        const auto found = fx.cluster_of_name.emplace(surfaces[s].name, static_cast<int>(fx.cluster_of_name.size()));
        fx.clustering.surfaces.push_back({static_cast<int>(m), static_cast<int>(g), static_cast<int>(s)});
        fx.clustering.cluster.push_back(found.first->second);
      }
    }
  }
  fx.clustering.cluster_count = static_cast<int>(fx.cluster_of_name.size());
  return fx;
}

inline cohandle::LearnResult learn(const Fixture& fx, const cohandle::LearnOptions& options = {}, int threads = 1) {
  return cohandle::learn_handle_model(fx.collection, fx.segmentation, fx.abstractions, fx.clustering, options, threads);
}

// Handle index by name; -1 when absent.
inline int handle_index(const cohandle::HandleModel& model, const std::string& name) {
  for (std::size_t h = 0; h < model.handles.size(); ++h) {
    if (model.handles[h].name == name) return static_cast<int>(h);
  }
  return -1;
}

inline const cohandle::DofStatistics* find_dof(const cohandle::Handle& h, cohandle::Dof dof) {
  for (const auto& d : h.dofs) {
    if (d.dof == dof) return &d;
  }
  return nullptr;
}

}  // namespace learn_test
