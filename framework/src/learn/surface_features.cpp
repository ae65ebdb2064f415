// The 15-D surface feature of YK14 §4.2: e1 e2 e3, n, κ1 κ2 κ3.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/learn/seed_clusters.h"
#include "surface_geometry.h"

namespace cohandle {

namespace {

using learn_internal::SurfaceTriangles;

// The histogram covers signed normal curvatures in [-kMaxCurvature, kMaxCurvature] (1 / unit of
// the normalised shape, whose bounding-box diagonal is 1; a wheel of radius 0.05 has 20),
// shifted by half a bin so that the flat value 0 sits in the middle of a bin instead of on an
// edge, where noise would split a plane between two bins. Values beyond go to the end bins.
constexpr double kMaxCurvature = 32.0;
// Principal values closer than this (relative to the larger) span one degenerate eigenspace,
// whose basis is then chosen from the world axes (see stable_principal_axes).
constexpr double kDegenerateEigenvalue = 0.05;
// An axis takes its sign from the centroid when the centroid's offset along it is at least this
// share of the axis's root-mean-square extent about the centre.
constexpr double kSignFromCentroid = 0.5;

// The area second moment E[x x^T] and mean of the surface: exact on triangles (the limit of
// uniform sampling), else over its samples. Returns false when there is nothing to measure.
bool second_moments(const SurfaceTriangles& t, const MatrixX3d& samples, Eigen::Vector3d* mean, Eigen::Matrix3d* cov) {
  if (t.total_area > 0.0) {
    Eigen::Vector3d first = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < t.a.size(); ++i) {
      const Eigen::Vector3d s = t.a[i] + t.b[i] + t.c[i];
      first += t.area[i] * s / 3.0;
      // Integral of x x^T over a triangle: A/12 (a a^T + b b^T + c c^T + s s^T), s = a + b + c.
      second += t.area[i] / 12.0 *
                (t.a[i] * t.a[i].transpose() + t.b[i] * t.b[i].transpose() + t.c[i] * t.c[i].transpose() + s * s.transpose());
    }
    *mean = first / t.total_area;
    *cov = second / t.total_area - (*mean) * mean->transpose();
    return true;
  }
  if (samples.rows() == 0) return false;
  *mean = samples.colwise().mean().transpose();
  const MatrixX3d centred = samples.rowwise() - mean->transpose();
  *cov = centred.transpose() * centred / static_cast<double>(samples.rows());
  return true;
}

// Unit vectors of an orthonormal basis of the plane orthogonal to `normal`, taken from the
// world axes: the axis with the largest projection onto the plane (lowest index on ties),
// projected, and its cross with the normal.
std::pair<Eigen::Vector3d, Eigen::Vector3d> world_plane_basis(const Eigen::Vector3d& normal) {
  int best = 0;
  double best_len = -1.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d w = Eigen::Vector3d::Unit(k);
    const double len = (w - w.dot(normal) * normal).norm();
    if (len > best_len + 1e-12) {
      best = k;
      best_len = len;
    }
  }
  const Eigen::Vector3d w = Eigen::Vector3d::Unit(best);
  const Eigen::Vector3d u = (w - w.dot(normal) * normal).normalized();
  return {u, normal.cross(u).normalized()};
}

// Principal axes with stable directions. Within an eigenspace of (nearly) equal eigenvalues,
// e.g. the plane of a disk, any basis is an eigenbasis and the solver's choice jumps between
// shapes; the world-axis basis keeps equal surfaces' features equal.
Eigen::Matrix3d stable_principal_axes(const Eigen::Matrix3d& cov) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d lambda = eig.eigenvalues().reverse().cwiseMax(0.0);  // descending
  Eigen::Matrix3d V = eig.eigenvectors().rowwise().reverse();
  auto near = [&](int a, int b) {
    const double hi = std::max(lambda[a], lambda[b]);
    return hi <= 1e-14 || std::abs(lambda[a] - lambda[b]) <= kDegenerateEigenvalue * hi;
  };
  const bool n12 = near(0, 1), n23 = near(1, 2);
  Eigen::Matrix3d axes = V;
  if (n12 && n23) {
    axes = Eigen::Matrix3d::Identity();
  } else if (n12) {
    auto [u, w] = world_plane_basis(V.col(2));
    axes << u, w, V.col(2);
  } else if (n23) {
    auto [u, w] = world_plane_basis(V.col(0));
    axes << V.col(0), u, w;
  }
  // Order by the variance along each axis (the substituted bases are not eigenvectors).
  std::array<int, 3> order{0, 1, 2};
  Eigen::Vector3d var;
  for (int k = 0; k < 3; ++k) var[k] = axes.col(k).dot(cov * axes.col(k));
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return var[a] > var[b] + 1e-15; });
  Eigen::Matrix3d out;
  for (int k = 0; k < 3; ++k) out.col(k) = axes.col(order[static_cast<std::size_t>(k)]);
  return out;
}

// Flips v so that its largest-magnitude component (first such on near ties) is positive.
template <class Vec>
void fix_sign(Vec& v) {
  Eigen::Index best = 0;
  for (Eigen::Index k = 1; k < v.size(); ++k) {
    if (std::abs(v[k]) > std::abs(v[best]) + 1e-9) best = k;
  }
  if (v[best] < 0.0) v = -v;
}

// Signed normal curvature across every edge shared by two triangles of the surface (creases
// with neighbouring surfaces are the handles' borders, not their curvature): the dihedral
// angle θ over the distance between the two triangles' centroids measured across the edge,
// (h1 + h2) / 3 with h the heights on the edge; positive where the surface is convex. Each
// edge weighs (A1 + A2) / 3, the area it stands for. A surface without interior edges is flat.
Eigen::VectorXd curvature_histogram(const SegmentAbstraction& segment, const Surface& surface, int bins) {
  Eigen::VectorXd h = Eigen::VectorXd::Zero(bins);
  const double width = 2.0 * kMaxCurvature / bins;
  const int zero_bin = (bins - 1) / 2;
  const double lo = -(zero_bin + 0.5) * width;
  const Mesh& volume = segment.volume;
  const int vertex_count = static_cast<int>(volume.V.rows());
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (int f : surface.faces) {
    if (f < 0 || f >= volume.F.rows()) continue;
    bool valid = true;
    for (int k = 0; k < 3; ++k) valid = valid && volume.F(f, k) >= 0 && volume.F(f, k) < vertex_count;
    if (!valid) continue;
    for (int k = 0; k < 3; ++k) {
      int a = volume.F(f, k), b = volume.F(f, (k + 1) % 3);
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  }
  auto vertex = [&](int v) -> Eigen::Vector3d { return volume.V.row(v).transpose(); };
  double total = 0.0;
  for (const auto& [edge, faces] : edge_faces) {
    if (faces.size() != 2) continue;
    const int f1 = faces[0], f2 = faces[1];
    const int a = edge.first, b = edge.second;  // lambdas cannot capture structured bindings in C++17
    const Eigen::Vector3d p = vertex(a), q = vertex(b);
    const double len = (q - p).norm();
    if (!(len > 0.0)) continue;
    auto opposite = [&](int f) {
      for (int k = 0; k < 3; ++k) {
        const int v = volume.F(f, k);
        if (v != a && v != b) return vertex(v);
      }
      return vertex(volume.F(f, 0));
    };
    auto normal_of = [&](int f) {
      return Eigen::Vector3d((vertex(volume.F(f, 1)) - vertex(volume.F(f, 0))).cross(vertex(volume.F(f, 2)) - vertex(volume.F(f, 0))));
    };
    const Eigen::Vector3d m1 = normal_of(f1), m2 = normal_of(f2);
    const double A1 = 0.5 * m1.norm(), A2 = 0.5 * m2.norm();
    if (!(A1 > 0.0) || !(A2 > 0.0)) continue;
    const Eigen::Vector3d n1 = m1.normalized(), n2 = m2.normalized();
    double theta = std::atan2(n1.cross(n2).norm(), n1.dot(n2));
    if ((opposite(f2) - p).dot(n1) > 0.0) theta = -theta;  // concave
    const double across = (2.0 * A1 / len + 2.0 * A2 / len) / 3.0;
    const double kappa = theta / across;
    const double weight = (A1 + A2) / 3.0;
    int bin = static_cast<int>(std::floor((kappa - lo) / width));
    bin = std::clamp(bin, 0, bins - 1);
    h[bin] += weight;
    total += weight;
  }
  if (total > 0.0) {
    h /= total;
  } else {
    h[zero_bin] = 1.0;
  }
  return h;
}

}  // namespace

Eigen::MatrixXd surface_features(const std::vector<Abstraction>& abstractions, const std::vector<SurfaceRef>& surfaces,
                                 const std::vector<int>& seed, int seed_count, const SeedOptions& options, int threads) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError("seed options: " + why);
  if (seed.size() != surfaces.size()) {
    throw InputError("surface_features: " + std::to_string(seed.size()) + " seed ids for " +
                     std::to_string(surfaces.size()) + " surfaces");
  }
  for (int s : seed) {
    if (s < 0 || s >= seed_count) {
      throw InputError("surface_features: seed id " + std::to_string(s) + " outside [0, " + std::to_string(seed_count) + ")");
    }
  }
  const std::size_t n = surfaces.size();
  const int bins = options.curvature_bins;
  Eigen::MatrixXd features = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), 15);
  Eigen::MatrixXd histograms(static_cast<Eigen::Index>(n), bins);

  parallel_for(n, threads, [&](std::size_t i) {
    const SurfaceRef& r = surfaces[i];
    if (r.shape < 0 || static_cast<std::size_t>(r.shape) >= abstractions.size() || r.segment < 0 ||
        static_cast<std::size_t>(r.segment) >= abstractions[static_cast<std::size_t>(r.shape)].segments.size()) {
      throw InputError("surface reference " + std::to_string(i) + " does not name a segment of the abstractions");
    }
    const SegmentAbstraction& segment =
        abstractions[static_cast<std::size_t>(r.shape)].segments[static_cast<std::size_t>(r.segment)];
    if (r.surface < 0 || static_cast<std::size_t>(r.surface) >= segment.surfaces.size()) {
      throw InputError("surface reference " + std::to_string(i) + " does not name a surface of its segment");
    }
    const Surface& surface = segment.surfaces[static_cast<std::size_t>(r.surface)];
    const auto row = static_cast<Eigen::Index>(i);
    const SurfaceTriangles t =
        learn_internal::surface_triangles(segment, surface, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
    Eigen::Vector3d mean;
    Eigen::Matrix3d cov;
    if (second_moments(t, surface.samples, &mean, &cov)) {
      // YK14 §4.2: e1 e2 e3 carry the surface's *relative position* as well as its spread, so
      // the PCA is of the sampled points about the shape's bounding-box centre (the origin of
      // the normalised frame): the uncentred second moment E[x x^T] = Cov + mean mean^T. A
      // small surface far from the centre then has e1 ≈ its centroid, and two wheels or the
      // +x faces of two parts no longer coincide.
      Eigen::Matrix3d moment = cov + mean * mean.transpose();
      moment = 0.5 * (moment + moment.transpose());
      const Eigen::Matrix3d axes = stable_principal_axes(moment);
      for (int k = 0; k < 3; ++k) {
        const double sigma = std::sqrt(std::max(0.0, axes.col(k).dot(moment * axes.col(k))));
        Eigen::Vector3d e = sigma * axes.col(k);
        // An axis along which the centroid lies clearly off-centre points towards it (so a
        // front-left wheel and a back-right one are not mirror images of one feature); other
        // axes take the largest-component-positive sign.
        const double offset = axes.col(k).dot(mean);
        if (std::abs(offset) >= kSignFromCentroid * sigma) {
          if (offset < 0.0) e = -e;
        } else {
          fix_sign(e);
        }
        features.block<1, 3>(row, 3 * k) = e.transpose();
      }
    }
    // n: the abstractor's area-weighted mean outward normal (zero for a closed tube).
    features.block<1, 3>(row, 9) = surface.normal.transpose();
    histograms.row(row) = curvature_histogram(segment, surface, bins).transpose();
  });

  // κ: per seed cluster, the centred histograms projected onto their top three principal
  // vectors. A seed of one surface, or one whose histograms are all equal, has no principal
  // direction and gets κ = 0, as do directions beyond the histograms' rank.
  std::vector<std::vector<int>> members(static_cast<std::size_t>(seed_count));
  for (std::size_t i = 0; i < n; ++i) members[static_cast<std::size_t>(seed[i])].push_back(static_cast<int>(i));
  parallel_for(members.size(), threads, [&](std::size_t s) {
    const std::vector<int>& m = members[s];
    if (m.size() < 2) return;
    Eigen::MatrixXd H(static_cast<Eigen::Index>(m.size()), bins);
    for (std::size_t k = 0; k < m.size(); ++k) H.row(static_cast<Eigen::Index>(k)) = histograms.row(m[k]);
    const Eigen::RowVectorXd mean = H.colwise().mean();
    const Eigen::MatrixXd centred = H.rowwise() - mean;
    const Eigen::MatrixXd C = centred.transpose() * centred / static_cast<double>(m.size());
    const double trace = C.trace();
    if (!(trace > 1e-14)) return;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
    for (int k = 0; k < 3 && k < bins; ++k) {
      const Eigen::Index col = bins - 1 - k;  // eigenvalues ascending
      if (!(eig.eigenvalues()[col] > 1e-10 * trace)) break;
      Eigen::VectorXd v = eig.eigenvectors().col(col);
      fix_sign(v);
      for (std::size_t j = 0; j < m.size(); ++j) {
        features(m[j], 12 + k) = centred.row(static_cast<Eigen::Index>(j)).dot(v.transpose());
      }
    }
  });
  return features;
}

}  // namespace cohandle
