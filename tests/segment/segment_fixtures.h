#pragma once
// Meshes for the segment tests, built in code: boxes tessellated on coordinate grids (so that
// boxes glued face to face share edges), cylinders, mirror images.
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <vector>

#include "cohandle/model/mesh.h"

namespace cohandle::test {

/// Accumulates triangles; vertices with identical coordinates are shared unless `split`.
class MeshBuilder {
 public:
  explicit MeshBuilder(bool split = false) : split_(split) {}

  int vertex(const Eigen::Vector3d& p) {
    const std::array<double, 3> key{p.x(), p.y(), p.z()};
    if (!split_) {
      auto it = ids_.find(key);
      if (it != ids_.end()) return it->second;
    }
    points_.push_back(p);
    const int id = static_cast<int>(points_.size()) - 1;
    ids_[key] = id;
    return id;
  }
  void triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    faces_.push_back({vertex(a), vertex(b), vertex(c)});
  }
  /// Counter-clockwise seen from the side the face looks to.
  void quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
    triangle(a, b, c);
    triangle(a, c, d);
  }
  /// The faces of the box [lo, hi], each tessellated on the grid of the coordinates in
  /// `cuts[axis]` (which must include lo and hi); `skip(normal_axis, sign, cell_centre)`
  /// leaves a cell out. Faces look outward.
  void box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::array<std::vector<double>, 3>& cuts,
           const std::function<bool(int, int, const Eigen::Vector3d&)>& skip = {}) {
    for (int k = 0; k < 3; ++k) {
      const int u = (k + 1) % 3, v = (k + 2) % 3;
      for (int sign : {-1, 1}) {
        for (std::size_t i = 0; i + 1 < cuts[u].size(); ++i) {
          for (std::size_t j = 0; j + 1 < cuts[v].size(); ++j) {
            auto at = [&](double cu, double cv) {
              Eigen::Vector3d p;
              p[k] = sign > 0 ? hi[k] : lo[k];
              p[u] = cu;
              p[v] = cv;
              return p;
            };
            const Eigen::Vector3d centre = 0.5 * (at(cuts[u][i], cuts[v][j]) + at(cuts[u][i + 1], cuts[v][j + 1]));
            if (skip && skip(k, sign, centre)) continue;
            const Eigen::Vector3d a = at(cuts[u][i], cuts[v][j]), b = at(cuts[u][i + 1], cuts[v][j]),
                                  c = at(cuts[u][i + 1], cuts[v][j + 1]), d = at(cuts[u][i], cuts[v][j + 1]);
            if (sign > 0) quad(a, b, c, d);
            else quad(a, d, c, b);
          }
        }
      }
    }
  }
  void box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    box(lo, hi, {std::vector<double>{lo.x(), hi.x()}, {lo.y(), hi.y()}, {lo.z(), hi.z()}});
  }
  /// A closed cylinder along x with `around` sides; caps are fans sharing the rim vertices.
  void cylinder(const Eigen::Vector3d& centre, double radius, double length, int around) {
    const double pi = 3.14159265358979323846;
    auto rim = [&](int j, double x) {
      const double a = 2 * pi * j / around;
      return Eigen::Vector3d(centre.x() + x, centre.y() + radius * std::cos(a), centre.z() + radius * std::sin(a));
    };
    const double h = length / 2;
    for (int j = 0; j < around; ++j) {
      quad(rim(j, -h), rim(j + 1, -h), rim(j + 1, h), rim(j, h));
      triangle(centre + Eigen::Vector3d(h, 0, 0), rim(j, h), rim(j + 1, h));
      triangle(centre - Eigen::Vector3d(h, 0, 0), rim(j + 1, -h), rim(j, -h));
    }
  }
  /// Adds the mirror image (x -> -x, orientation kept outward) of everything built so far.
  void mirror_x() {
    const std::vector<std::array<int, 3>> faces = faces_;
    for (const auto& f : faces) {
      auto m = [&](int i) { return Eigen::Vector3d(-points_[i].x(), points_[i].y(), points_[i].z()); };
      triangle(m(f[0]), m(f[2]), m(f[1]));
    }
  }
  Mesh mesh() const {
    Mesh out;
    out.V.resize(static_cast<Eigen::Index>(points_.size()), 3);
    for (std::size_t i = 0; i < points_.size(); ++i) out.V.row(static_cast<Eigen::Index>(i)) = points_[i].transpose();
    out.F.resize(static_cast<Eigen::Index>(faces_.size()), 3);
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      out.F.row(static_cast<Eigen::Index>(f)) << faces_[f][0], faces_[f][1], faces_[f][2];
    }
    return out;
  }

 private:
  bool split_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<std::array<int, 3>> faces_;
  std::map<std::array<double, 3>, int> ids_;
};

/// A block with a smaller block fused on its top (one closed surface, shared edges along the
/// junction): the junction is a closed loop of concave 90° creases.
inline Mesh fused_blocks() {
  MeshBuilder b;
  b.box({0, 0, 0}, {2, 1, 2}, {std::vector<double>{0, 0.5, 1.5, 2}, {0, 1}, {0, 0.5, 1.5, 2}},
        [](int axis, int sign, const Eigen::Vector3d& c) {
          return axis == 1 && sign > 0 && c.x() > 0.5 && c.x() < 1.5 && c.z() > 0.5 && c.z() < 1.5;
        });
  b.box({0.5, 1, 0.5}, {1.5, 2, 1.5}, {std::vector<double>{0.5, 1.5}, {1, 2}, {0.5, 1.5}},
        [](int axis, int sign, const Eigen::Vector3d&) { return axis == 1 && sign < 0; });
  return b.mesh();
}

}  // namespace cohandle::test
