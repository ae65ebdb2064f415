#include "cohandle/geometry/arap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "cohandle/core/format_number.h"
#include "cohandle/core/parallel.h"
#include "cohandle/error.h"

namespace cohandle {

namespace {

// The weight a corner of an equilateral triangle gives its opposite edge, 0.5 * cot(60°): what a
// degenerate triangle contributes to each of its edges, so that it still ties its vertices
// together with a weight on the scale of a well-shaped neighbour.
constexpr double kUniformWeight = 0.28867513459481287;
// Clamped cotangent weights are floored here rather than at zero: an edge whose summed weight is
// zero (a sliver pair of obtuse triangles) would otherwise drop out of the Laplacian and could cut a
// connected part in two, leaving a block with no fixed vertex and a singular system.
constexpr double kMinWeight = 1e-6 * kUniformWeight;
// A triangle whose doubled area is below this fraction of its longest squared edge is degenerate.
constexpr double kDegenerateRatio = 1e-10;
// Energies below this fraction of the rest edges' weighted squared lengths are rounding noise.
constexpr double kZeroEnergy = 1e-24;
// Vertices per work item of the parallel loops (large enough to amortise the call).
constexpr std::size_t kBlock = 512;

std::string vertex_text(Eigen::Index i) { return std::to_string(static_cast<long long>(i)); }

// The rotation R maximising tr(R S) (Sorkine & Alexa 2007, Eq. 6: S = U Σ V^T, R = V U^T, the
// sign of U's last column flipped when V U^T is a reflection). Computed from the eigenvectors of
// S^T S (closed form; it made a whole ARAP iteration 1.8-3x faster than Eigen's JacobiSVD did,
// bench/arap_bench): v_1, v_2 the eigenvectors of the two largest eigenvalues, v_3 = v_1 x v_2,
// u_k = S v_k / σ_k for k = 1, 2 (u_2 orthogonalised against u_1), u_3 = u_1 x u_2.
// Both factors proper is the reflection fix: the smallest singular value takes the sign that
// keeps det R = +1. A flat one-ring (rank 2) is fine: u_3 is completed by the cross product.
// Near rank 1 (sigma_2 < 1e-3 sigma_1: collinear one-rings, fins) the eigenvectors of the small
// eigenvalues are too inaccurate, and the iterative SVD decides. On random, flat, near-isotropic
// matrices tr(R S) agrees with the SVD's to 3e-15 relative.
Eigen::Matrix3d best_rotation(const Eigen::Matrix3d& S) {
  const double scale = S.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d Sn = S / scale;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(Sn.transpose() * Sn);
  const Eigen::Vector3d lambda = eig.eigenvalues();  // increasing
  if (eig.info() == Eigen::Success && lambda[1] > 1e-6 * lambda[2]) {
    Eigen::Matrix3d V;
    V.col(0) = eig.eigenvectors().col(2);
    V.col(1) = eig.eigenvectors().col(1);
    V.col(2) = V.col(0).cross(V.col(1));
    Eigen::Matrix3d U;
    U.col(0) = (Sn * V.col(0)).normalized();
    Eigen::Vector3d u1 = Sn * V.col(1);
    u1 -= u1.dot(U.col(0)) * U.col(0);
    U.col(1) = u1.normalized();
    U.col(2) = U.col(0).cross(U.col(1));
    return V * U.transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(Sn, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  Eigen::Matrix3d R = svd.matrixV() * U.transpose();
  if (R.determinant() < 0.0) {
    U.col(2) *= -1.0;  // Eigen sorts singular values decreasing: column 2 is the smallest
    R = svd.matrixV() * U.transpose();
  }
  return R;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<std::size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      parent[static_cast<std::size_t>(a)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    // The smaller index is the root, so roots do not depend on the order of the faces.
    if (a < b) std::swap(a, b);
    parent[static_cast<std::size_t>(a)] = b;
  }
};

}  // namespace

bool ArapOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (max_iterations < 1) {
    return fail("ArapOptions::max_iterations is " + std::to_string(max_iterations) + "; it must be at least 1");
  }
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    return fail("ArapOptions::tolerance is " + format_number(tolerance) + "; it must be a finite number >= 0");
  }
  return true;
}

struct ArapSolver::Impl {
  ArapOptions options;
  MatrixX3d rest;
  std::vector<int> fixed;
  // Symmetric adjacency in CSR form: the neighbours of i are nbr[offset[i] .. offset[i+1]) with
  // the edge weights w (each undirected edge is stored in both cells).
  std::vector<int> offset;
  std::vector<int> nbr;
  std::vector<double> weight;
  std::vector<Eigen::Vector3d> rest_edge;  // p_i - p_j at rest, per (i, neighbour k)
  // Per vertex: its row in the free system (-1 if fixed or in an unconstrained part), its row in
  // fixed_positions (-1 if free), and whether its part has a fixed vertex.
  std::vector<int> free_index;
  std::vector<int> fixed_slot;
  std::vector<char> active;
  std::vector<int> free_vertices;
  // Sum over the edges of w |p_i - p_j|^2 at rest: the energy's natural scale, for the floor
  // below which it counts as zero.
  double energy_scale = 0.0;
  int part_count = 0;
  int constrained_part_count = 0;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;

  int vertex_count() const { return static_cast<int>(rest.rows()); }

  // Local step (Sorkine & Alexa 2007, Eq. 6): per active vertex the rotation that best maps its
  // rest cell onto the current one, and the cell's energy at that rotation.
  void local_step(const MatrixX3d& P, std::vector<Eigen::Matrix3d>& R, std::vector<double>& cell_energy) const {
    const std::size_t n = static_cast<std::size_t>(vertex_count());
    const std::size_t blocks = (n + kBlock - 1) / kBlock;
    parallel_for(blocks, options.threads, [&](std::size_t b) {
      const std::size_t end = std::min(n, (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < end; ++i) {
        if (!active[i]) {
          R[i].setIdentity();
          cell_energy[i] = 0.0;
          continue;
        }
        const Eigen::Vector3d qi = P.row(static_cast<Eigen::Index>(i)).transpose();
        Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
        for (int k = offset[i]; k < offset[i + 1]; ++k) {
          const Eigen::Index j = nbr[static_cast<std::size_t>(k)];
          const Eigen::Vector3d e_new = qi - P.row(j).transpose();
          S.noalias() += (weight[static_cast<std::size_t>(k)] * rest_edge[static_cast<std::size_t>(k)]) * e_new.transpose();
        }
        const Eigen::Matrix3d Ri = best_rotation(S);
        double e_sum = 0.0;
        for (int k = offset[i]; k < offset[i + 1]; ++k) {
          const Eigen::Index j = nbr[static_cast<std::size_t>(k)];
          const Eigen::Vector3d e_new = qi - P.row(j).transpose();
          e_sum += weight[static_cast<std::size_t>(k)] * (e_new - Ri * rest_edge[static_cast<std::size_t>(k)]).squaredNorm();
        }
        R[i] = Ri;
        cell_energy[i] = e_sum;
      }
    });
  }

  // Global step (Eq. 9): L p' = b with b_i = sum_j w_ij/2 (R_i + R_j)(p_i - p_j), the fixed
  // vertices moved to the right-hand side. Writes the free rows of P.
  void global_step(const std::vector<Eigen::Matrix3d>& R, const MatrixX3d& fixed_positions, MatrixX3d& P) const {
    const std::size_t m = free_vertices.size();
    if (m == 0) return;
    Eigen::MatrixXd B(static_cast<Eigen::Index>(m), 3);
    const std::size_t blocks = (m + kBlock - 1) / kBlock;
    parallel_for(blocks, options.threads, [&](std::size_t blk) {
      const std::size_t end = std::min(m, (blk + 1) * kBlock);
      for (std::size_t r = blk * kBlock; r < end; ++r) {
        const std::size_t i = static_cast<std::size_t>(free_vertices[r]);
        Eigen::Vector3d b = Eigen::Vector3d::Zero();
        for (int k = offset[i]; k < offset[i + 1]; ++k) {
          const std::size_t j = static_cast<std::size_t>(nbr[static_cast<std::size_t>(k)]);
          const double w = weight[static_cast<std::size_t>(k)];
          b += 0.5 * w * ((R[i] + R[j]) * rest_edge[static_cast<std::size_t>(k)]);
          if (fixed_slot[j] >= 0) b += w * fixed_positions.row(fixed_slot[j]).transpose();
        }
        B.row(static_cast<Eigen::Index>(r)) = b.transpose();
      }
    });
    const Eigen::MatrixXd X = ldlt.solve(B);
    for (std::size_t r = 0; r < m; ++r) P.row(free_vertices[r]) = X.row(static_cast<Eigen::Index>(r));
  }
};

ArapSolver::ArapSolver(const Mesh& mesh, std::vector<int> fixed, const ArapOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  std::string why;
  if (!options.is_valid(&why)) throw InputError(why + " (fix the ARAP options)");
  const Eigen::Index n = mesh.V.rows();
  if (n == 0 || mesh.F.rows() == 0) {
    throw InputError("ARAP needs a mesh with vertices and faces; got " + vertex_text(n) + " vertices and " +
                     vertex_text(mesh.F.rows()) + " faces");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!mesh.V.row(i).allFinite()) {
      throw InputError("ARAP: vertex " + vertex_text(i) + " of the mesh is not finite (fix or drop it)");
    }
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.F(f, c);
      if (v < 0 || v >= n) {
        throw InputError("ARAP: face " + vertex_text(f) + " names vertex " + std::to_string(v) + " but the mesh has " +
                         vertex_text(n) + " vertices (fix the face indices)");
      }
    }
  }
  s.options = options;
  s.rest = mesh.V;
  s.fixed = std::move(fixed);
  s.fixed_slot.assign(static_cast<std::size_t>(n), -1);
  for (std::size_t k = 0; k < s.fixed.size(); ++k) {
    const int v = s.fixed[k];
    if (v < 0 || v >= n) {
      throw InputError("ARAP: fixed vertex " + std::to_string(v) + " (entry " + std::to_string(k) +
                       ") is not a vertex of the mesh, which has " + vertex_text(n) + " vertices");
    }
    if (s.fixed_slot[static_cast<std::size_t>(v)] >= 0) {
      throw InputError("ARAP: vertex " + std::to_string(v) + " is listed twice among the fixed vertices (entries " +
                       std::to_string(s.fixed_slot[static_cast<std::size_t>(v)]) + " and " + std::to_string(k) +
                       "); list each once");
    }
    s.fixed_slot[static_cast<std::size_t>(v)] = static_cast<int>(k);
  }

  // Cotangent weights per undirected edge, summed over every face that has the edge (any number:
  // non-manifold edges simply collect more terms).
  struct EdgeWeight {
    int a, b;
    double w;
  };
  std::vector<EdgeWeight> edges;
  edges.reserve(static_cast<std::size_t>(mesh.F.rows()) * 3);
  UnionFind parts(static_cast<int>(n));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int idx[3] = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
    if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) continue;
    parts.unite(idx[0], idx[1]);
    parts.unite(idx[1], idx[2]);
    const Eigen::Vector3d p[3] = {mesh.V.row(idx[0]).transpose(), mesh.V.row(idx[1]).transpose(),
                                  mesh.V.row(idx[2]).transpose()};
    const double area2 = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    const double longest = std::max({(p[1] - p[0]).squaredNorm(), (p[2] - p[1]).squaredNorm(),
                                     (p[0] - p[2]).squaredNorm()});
    const bool degenerate = !(area2 > kDegenerateRatio * longest);
    for (int c = 0; c < 3; ++c) {
      // Corner c is opposite the edge (c+1, c+2): w += cot(angle at c) / 2.
      const int j = (c + 1) % 3, k = (c + 2) % 3;
      double w = kUniformWeight;
      if (!degenerate) {
        const Eigen::Vector3d u = p[j] - p[c], v = p[k] - p[c];
        w = 0.5 * u.dot(v) / area2;
      }
      edges.push_back({std::min(idx[j], idx[k]), std::max(idx[j], idx[k]), w});
    }
  }
  std::sort(edges.begin(), edges.end(),
            [](const EdgeWeight& x, const EdgeWeight& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  std::vector<EdgeWeight> merged;
  for (const EdgeWeight& e : edges) {
    if (!merged.empty() && merged.back().a == e.a && merged.back().b == e.b) {
      merged.back().w += e.w;
    } else {
      merged.push_back(e);
    }
  }
  for (EdgeWeight& e : merged) {
    e.w = std::max(e.w, kMinWeight);  // clamp negative cotangent sums
    s.energy_scale += e.w * (mesh.V.row(e.a) - mesh.V.row(e.b)).squaredNorm();
  }

  s.offset.assign(static_cast<std::size_t>(n) + 1, 0);
  for (const EdgeWeight& e : merged) {
    ++s.offset[static_cast<std::size_t>(e.a) + 1];
    ++s.offset[static_cast<std::size_t>(e.b) + 1];
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) s.offset[i + 1] += s.offset[i];
  s.nbr.resize(2 * merged.size());
  s.weight.resize(2 * merged.size());
  {
    std::vector<int> fill(s.offset.begin(), s.offset.end() - 1);
    for (const EdgeWeight& e : merged) {
      s.nbr[static_cast<std::size_t>(fill[static_cast<std::size_t>(e.a)])] = e.b;
      s.weight[static_cast<std::size_t>(fill[static_cast<std::size_t>(e.a)]++)] = e.w;
      s.nbr[static_cast<std::size_t>(fill[static_cast<std::size_t>(e.b)])] = e.a;
      s.weight[static_cast<std::size_t>(fill[static_cast<std::size_t>(e.b)]++)] = e.w;
    }
  }

  s.rest_edge.resize(s.nbr.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int k = s.offset[static_cast<std::size_t>(i)]; k < s.offset[static_cast<std::size_t>(i) + 1]; ++k) {
      s.rest_edge[static_cast<std::size_t>(k)] = (mesh.V.row(i) - mesh.V.row(s.nbr[static_cast<std::size_t>(k)])).transpose();
    }
  }

  // Parts with a fixed vertex take part in the solve; the others keep their rest pose.
  std::vector<char> root_constrained(static_cast<std::size_t>(n), 0);
  std::vector<char> root_seen(static_cast<std::size_t>(n), 0);
  for (int v : s.fixed) root_constrained[static_cast<std::size_t>(parts.find(v))] = 1;
  s.active.assign(static_cast<std::size_t>(n), 0);
  s.free_index.assign(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    const std::size_t root = static_cast<std::size_t>(parts.find(i));
    if (!root_seen[root]) {
      root_seen[root] = 1;
      ++s.part_count;
      if (root_constrained[root]) ++s.constrained_part_count;
    }
    if (!root_constrained[root]) continue;
    s.active[static_cast<std::size_t>(i)] = 1;
    if (s.fixed_slot[static_cast<std::size_t>(i)] < 0) {
      s.free_index[static_cast<std::size_t>(i)] = static_cast<int>(s.free_vertices.size());
      s.free_vertices.push_back(i);
    }
  }

  // The Laplacian restricted to the free vertices: symmetric positive definite because every
  // free vertex is joined by positive weights to a fixed vertex of its part.
  const Eigen::Index m = static_cast<Eigen::Index>(s.free_vertices.size());
  if (m > 0) {
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(s.nbr.size() + static_cast<std::size_t>(m));
    for (Eigen::Index r = 0; r < m; ++r) {
      const std::size_t i = static_cast<std::size_t>(s.free_vertices[static_cast<std::size_t>(r)]);
      double diagonal = 0.0;
      for (int k = s.offset[i]; k < s.offset[i + 1]; ++k) {
        const double w = s.weight[static_cast<std::size_t>(k)];
        diagonal += w;
        const int c = s.free_index[static_cast<std::size_t>(s.nbr[static_cast<std::size_t>(k)])];
        if (c >= 0) triplets.emplace_back(r, c, -w);
      }
      triplets.emplace_back(r, r, diagonal);
    }
    Eigen::SparseMatrix<double> L(m, m);
    L.setFromTriplets(triplets.begin(), triplets.end());
    s.ldlt.compute(L);
    if (s.ldlt.info() != Eigen::Success) {
      throw NumericalError("ARAP: the Laplacian of " + vertex_text(m) + " free vertices could not be factorised");
    }
  }
}

ArapSolver::~ArapSolver() = default;
ArapSolver::ArapSolver(ArapSolver&&) noexcept = default;
ArapSolver& ArapSolver::operator=(ArapSolver&&) noexcept = default;

const std::vector<int>& ArapSolver::fixed() const { return impl_->fixed; }
int ArapSolver::free_vertex_count() const { return static_cast<int>(impl_->free_vertices.size()); }
int ArapSolver::part_count() const { return impl_->part_count; }
int ArapSolver::constrained_part_count() const { return impl_->constrained_part_count; }

ArapSolver::Result ArapSolver::solve(const MatrixX3d& fixed_positions, const MatrixX3d* initial) const {
  return run(fixed_positions, initial, true);
}

ArapSolver::Result ArapSolver::solve_positions(const MatrixX3d& fixed_positions, const MatrixX3d* initial) const {
  return run(fixed_positions, initial, false);
}

ArapSolver::Result ArapSolver::run(const MatrixX3d& fixed_positions, const MatrixX3d* initial, bool last_energy) const {
  const Impl& s = *impl_;
  const Eigen::Index n = s.rest.rows();
  if (fixed_positions.rows() != static_cast<Eigen::Index>(s.fixed.size())) {
    throw InputError("ARAP: got " + vertex_text(fixed_positions.rows()) + " fixed positions for " +
                     std::to_string(s.fixed.size()) + " fixed vertices (give one row per fixed vertex)");
  }
  for (Eigen::Index k = 0; k < fixed_positions.rows(); ++k) {
    if (!fixed_positions.row(k).allFinite()) {
      throw InputError("ARAP: the target of fixed vertex " + std::to_string(s.fixed[static_cast<std::size_t>(k)]) +
                       " (row " + vertex_text(k) + ") is not finite");
    }
  }
  if (initial != nullptr) {
    if (initial->rows() != n) {
      throw InputError("ARAP: the initial guess has " + vertex_text(initial->rows()) + " rows for " + vertex_text(n) +
                       " vertices");
    }
    if (!initial->allFinite()) throw InputError("ARAP: the initial guess is not finite");
  }

  Result result;
  result.V = s.rest;
  if (initial != nullptr) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (s.active[static_cast<std::size_t>(i)]) result.V.row(i) = initial->row(i);
    }
  }
  for (std::size_t k = 0; k < s.fixed.size(); ++k) result.V.row(s.fixed[k]) = fixed_positions.row(static_cast<Eigen::Index>(k));

  std::vector<Eigen::Matrix3d> R(static_cast<std::size_t>(n));
  std::vector<double> cell_energy(static_cast<std::size_t>(n), 0.0);
  // Summed in vertex order on this thread, so the energy does not depend on the thread count.
  auto total = [&] { return std::accumulate(cell_energy.begin(), cell_energy.end(), 0.0); };
  s.local_step(result.V, R, cell_energy);
  double energy = total();
  if (s.free_vertices.empty()) {
    // Nothing moves freely: the positions are given; the energy is what they cost.
    result.energy = energy;
    result.converged = true;
    return result;
  }
  for (int it = 1; it <= s.options.max_iterations; ++it) {
    s.global_step(R, fixed_positions, result.V);
    if (!last_energy && it == s.options.max_iterations) {
      // The positions are final; the local step would only price them.
      result.iterations = it;
      result.energy = std::numeric_limits<double>::quiet_NaN();
      return result;
    }
    s.local_step(result.V, R, cell_energy);
    const double next = total();
    result.iterations = it;
    // Relative change below the tolerance, or an energy that is zero to rounding (a rigid motion,
    // where the relative change is noise).
    const bool settled = std::abs(energy - next) <= s.options.tolerance * std::max(energy, next) ||
                         next <= kZeroEnergy * s.energy_scale;
    energy = next;
    if (settled) {
      result.converged = true;
      break;
    }
  }
  result.energy = energy;
  return result;
}

}  // namespace cohandle
