#include "cohandle/segment/reflective_symmetry.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <tuple>

#include <Eigen/Eigenvalues>

#include "closest_triangle_grid.h"
#include "cohandle/error.h"
#include "cohandle/segment/weld_vertices.h"

namespace cohandle {

using segment_internal::ClosestTriangleGrid;
using segment_internal::sample_surface;

namespace {

// Per-sample distances are capped so that one far-off asymmetric detail (a ladder on one side)
// cannot outweigh a symmetric rest; the cap is this many tolerances.
constexpr double kCapInTolerances = 5.0;

Eigen::Vector3d oriented(Eigen::Vector3d n) {
  Eigen::Index k = 0;
  n.cwiseAbs().maxCoeff(&k);
  return n[k] < 0.0 ? Eigen::Vector3d(-n) : n;
}

// Mean capped distance from the mirrored samples to the grid's faces. Stops as soon as the mean
// is sure to exceed `give_up` and returns the partial sum's mean, which then exceeds it too.
double mirrored_distance(const std::vector<Eigen::Vector3d>& samples, const ReflectionPlane& plane,
                         const ClosestTriangleGrid& grid, double cap, double give_up) {
  if (samples.empty()) return cap;
  const double n = static_cast<double>(samples.size());
  double sum = 0.0;
  for (const Eigen::Vector3d& p : samples) {
    sum += grid.closest(reflect(p, plane), cap).distance;
    if (sum > give_up * n) break;
  }
  return sum / n;
}

std::vector<int> every_face(const Mesh& mesh) {
  std::vector<int> faces(static_cast<std::size_t>(mesh.F.rows()));
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = static_cast<int>(f);
  return faces;
}

}  // namespace

bool SymmetryOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(tolerance > 0.0 && tolerance <= 0.5))
    return fail("symmetry tolerance is " + std::to_string(tolerance) + ", must be in (0, 0.5]");
  if (samples < 16 || samples > 1000000)
    return fail("symmetry samples is " + std::to_string(samples) + ", must be in [16, 1000000]");
  return true;
}

Eigen::Vector3d reflect(const Eigen::Vector3d& p, const ReflectionPlane& plane) {
  return p - 2.0 * (p - plane.point).dot(plane.normal) * plane.normal;
}

ReflectiveSymmetry find_reflective_symmetry(const Mesh& mesh, const SymmetryOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  const std::vector<int> faces = every_face(mesh);
  std::vector<Eigen::Vector3d> samples;
  sample_surface(mesh.V, mesh.F, faces, options.samples, &samples, nullptr);
  if (samples.empty()) throw InputError("the mesh has no faces of positive area; it has no symmetry to find");
  const double diag = bounding_box_diagonal(mesh.V);
  const Eigen::Vector3d box_centre = 0.5 * (mesh.V.colwise().maxCoeff() + mesh.V.colwise().minCoeff()).transpose();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : samples) centroid += p;
  centroid /= static_cast<double>(samples.size());

  ReflectiveSymmetry result;
  // The box centre is right for a symmetric model; the area centroid is better when an
  // asymmetric attachment stretches the box on one side.
  for (int axis = 0; axis < 3; ++axis) {
    for (const Eigen::Vector3d& point : {box_centre, centroid}) {
      ReflectionPlane plane;
      plane.normal = Eigen::Vector3d::Unit(axis);
      plane.point = point;
      plane.axis = axis;
      result.candidates.push_back(plane);
    }
  }
  if (options.pca_axes) {
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& p : samples) covariance += (p - centroid) * (p - centroid).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    for (int k = 2; k >= 0; --k) {
      ReflectionPlane plane;
      plane.normal = oriented(solver.eigenvectors().col(k));
      plane.point = centroid;
      result.candidates.push_back(plane);
    }
  }

  const ClosestTriangleGrid grid(mesh.V, mesh.F, faces);
  const double cap = kCapInTolerances * options.tolerance * diag;
  for (std::size_t i = 0; i < result.candidates.size(); ++i) {
    ReflectionPlane& plane = result.candidates[i];
    plane.score = mirrored_distance(samples, plane, grid, cap, options.tolerance * diag) / diag;
    if (plane.score <= options.tolerance &&
        (result.best < 0 || plane.score < result.candidates[result.best].score)) {
      result.best = static_cast<int>(i);
    }
  }
  return result;
}

std::vector<std::pair<int, int>> symmetric_segment_pairs(const Mesh& mesh, const std::vector<int>& face_segment,
                                                         int segment_count, const ReflectionPlane& plane,
                                                         double tolerance) {
  const double diag = bounding_box_diagonal(mesh.V);
  std::vector<std::vector<int>> faces(segment_count);
  for (std::size_t f = 0; f < face_segment.size(); ++f) faces[face_segment[f]].push_back(static_cast<int>(f));
  std::vector<std::vector<Eigen::Vector3d>> samples(segment_count);
  std::vector<Eigen::Vector3d> centroid(segment_count, Eigen::Vector3d::Zero());
  std::vector<double> size(segment_count, 0.0);
  for (int s = 0; s < segment_count; ++s) {
    // Enough samples for a small part to show its shape; bounded so big parts stay cheap.
    const int count = std::clamp(static_cast<int>(faces[s].size()) * 2, 64, 1000);
    sample_surface(mesh.V, mesh.F, faces[s], count, &samples[s], nullptr);
    if (samples[s].empty()) continue;
    Eigen::Vector3d lo = samples[s].front(), hi = lo;
    for (const Eigen::Vector3d& p : samples[s]) {
      centroid[s] += p;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    centroid[s] /= static_cast<double>(samples[s].size());
    size[s] = (hi - lo).norm();
  }
  const double cap = kCapInTolerances * tolerance * diag;
  std::vector<std::unique_ptr<ClosestTriangleGrid>> grids(segment_count);
  auto grid_of = [&](int s) -> const ClosestTriangleGrid& {
    if (!grids[s]) grids[s] = std::make_unique<ClosestTriangleGrid>(mesh.V, mesh.F, faces[s]);
    return *grids[s];
  };
  std::vector<std::tuple<double, int, int>> candidates;
  for (int a = 0; a < segment_count; ++a) {
    if (samples[a].empty()) continue;
    for (int b = a + 1; b < segment_count; ++b) {
      if (samples[b].empty()) continue;
      // Cheap tests first: the mirrored centroid must land near the other's, and the sizes agree.
      const double gap = (reflect(centroid[a], plane) - centroid[b]).norm();
      if (gap > std::max(2.0 * tolerance * diag, 0.25 * std::max(size[a], size[b]))) continue;
      if (std::abs(size[a] - size[b]) > 0.25 * std::max(size[a], size[b])) continue;
      // A segment straddling the plane is its own mirror image, not half of a pair.
      const double side_a = (centroid[a] - plane.point).dot(plane.normal);
      const double side_b = (centroid[b] - plane.point).dot(plane.normal);
      if (side_a * side_b >= 0.0) continue;
      const double ab = mirrored_distance(samples[a], plane, grid_of(b), cap, tolerance * diag) / diag;
      if (ab > tolerance) continue;
      const double ba = mirrored_distance(samples[b], plane, grid_of(a), cap, tolerance * diag) / diag;
      if (ba > tolerance) continue;
      candidates.emplace_back(std::max(ab, ba), a, b);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> used(segment_count, false);
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [score, a, b] : candidates) {
    if (used[a] || used[b]) continue;
    used[a] = used[b] = true;
    const bool a_positive = (centroid[a] - plane.point).dot(plane.normal) > 0.0;
    pairs.emplace_back(a_positive ? a : b, a_positive ? b : a);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace cohandle
