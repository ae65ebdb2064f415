#include "cohandle/geometry/sample_surface.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace cohandle {

namespace {

// std::uniform_real_distribution differs between standard libraries; the top 53 bits of the
// engine's output make a double in [0, 1) that does not.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

void check_face(const MatrixX3d& V, const MatrixX3i& F, int f) {
  if (f < 0 || f >= F.rows()) {
    throw std::invalid_argument("face index " + std::to_string(f) + " out of range [0, " + std::to_string(F.rows()) +
                                ")");
  }
  for (int k = 0; k < 3; ++k) {
    if (F(f, k) < 0 || F(f, k) >= V.rows()) {
      throw std::invalid_argument("face " + std::to_string(f) + " has vertex index " + std::to_string(F(f, k)) +
                                  " out of range [0, " + std::to_string(V.rows()) + ")");
    }
  }
}

Eigen::Vector3d face_cross(const MatrixX3d& V, const MatrixX3i& F, int f) {
  Eigen::Vector3d a = V.row(F(f, 0)).transpose();
  Eigen::Vector3d b = V.row(F(f, 1)).transpose();
  Eigen::Vector3d c = V.row(F(f, 2)).transpose();
  return (b - a).cross(c - a);
}

}  // namespace

double faces_area(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces) {
  double area = 0.0;
  for (int f : faces) {
    check_face(V, F, f);
    area += 0.5 * face_cross(V, F, f).norm();
  }
  return area;
}

SurfaceSamples sample_surface(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces, int count,
                              std::uint64_t seed) {
  if (count < 1) throw std::invalid_argument("sample count must be >= 1, got " + std::to_string(count));
  std::vector<double> cumulative(faces.size());
  double total = 0.0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    check_face(V, F, faces[i]);
    total += 0.5 * face_cross(V, F, faces[i]).norm();
    cumulative[i] = total;
  }
  if (!(total > 0.0)) throw std::invalid_argument("the faces to sample have no area");

  std::mt19937_64 rng(seed);
  SurfaceSamples out;
  out.points.resize(count, 3);
  out.normals.resize(count, 3);
  out.faces.resize(static_cast<std::size_t>(count));
  for (int s = 0; s < count; ++s) {
    double u = uniform01(rng) * total;
    // upper_bound skips zero-area faces: their cumulative value equals the previous one's.
    std::size_t i = static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) -
                                             cumulative.begin());
    if (i >= faces.size()) {
      // u rounded up to the total: take the last face with area.
      i = faces.size() - 1;
      while (i > 0 && cumulative[i] == cumulative[i - 1]) --i;
    }
    const int f = faces[i];
    Eigen::Vector3d a = V.row(F(f, 0)).transpose();
    Eigen::Vector3d b = V.row(F(f, 1)).transpose();
    Eigen::Vector3d c = V.row(F(f, 2)).transpose();
    // Uniform point in a triangle from two uniforms (the square-root warp of the unit square).
    const double r1 = std::sqrt(uniform01(rng));
    const double r2 = uniform01(rng);
    out.points.row(s) = ((1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * c).transpose();
    Eigen::Vector3d n = (b - a).cross(c - a);
    out.normals.row(s) = (n / n.norm()).transpose();
    out.faces[static_cast<std::size_t>(s)] = f;
  }
  return out;
}

}  // namespace cohandle
