#include "cohandle/geometry/arap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>

#include "cohandle/error.h"

using namespace cohandle;

namespace {

const double kPi = std::acos(-1.0);

// An open tube along +x: `rings` rings of `around` vertices, radius r, length `length`; vertex
// ring * around + k.
Mesh tube(int around, int rings, double radius, double length, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  Mesh m;
  m.V.resize(around * rings, 3);
  for (int i = 0; i < rings; ++i) {
    for (int k = 0; k < around; ++k) {
      const double a = 2.0 * kPi * k / around;
      m.V.row(i * around + k) = offset.transpose() +
                                Eigen::RowVector3d(length * i / (rings - 1), radius * std::cos(a), radius * std::sin(a));
    }
  }
  m.F.resize(2 * around * (rings - 1), 3);
  int f = 0;
  for (int i = 0; i + 1 < rings; ++i) {
    for (int k = 0; k < around; ++k) {
      const int a = i * around + k, b = i * around + (k + 1) % around;
      const int c = a + around, d = b + around;
      m.F.row(f++) = Eigen::RowVector3i(a, b, d);
      m.F.row(f++) = Eigen::RowVector3i(a, d, c);
    }
  }
  return m;
}

std::vector<int> ring_vertices(int around, std::vector<int> rings) {
  std::vector<int> out;
  for (int r : rings) {
    for (int k = 0; k < around; ++k) out.push_back(r * around + k);
  }
  return out;
}

MatrixX3d rows_of(const MatrixX3d& V, const std::vector<int>& idx) {
  MatrixX3d out(static_cast<Eigen::Index>(idx.size()), 3);
  for (std::size_t k = 0; k < idx.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = V.row(idx[k]);
  return out;
}

MatrixX3d transformed(const MatrixX3d& V, const Eigen::Affine3d& T) {
  MatrixX3d out(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) out.row(i) = (T * Eigen::Vector3d(V.row(i).transpose())).transpose();
  return out;
}

// Mean over the mesh's edges of |l' - l| / l.
double mean_edge_strain(const Mesh& rest, const MatrixX3d& V) {
  double sum = 0.0;
  int count = 0;
  for (Eigen::Index f = 0; f < rest.F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int a = rest.F(f, c), b = rest.F(f, (c + 1) % 3);
      const double l = (rest.V.row(a) - rest.V.row(b)).norm();
      sum += std::abs((V.row(a) - V.row(b)).norm() - l) / l;
      ++count;
    }
  }
  return sum / count;
}

// Linear Laplacian editing with the same cotangent weights: L x = L p (the rest Laplacian
// coordinates kept, no rotation), fixed vertices eliminated. The baseline ARAP improves on.
MatrixX3d laplacian_editing(const Mesh& mesh, const std::vector<int>& fixed, const MatrixX3d& targets) {
  const Eigen::Index n = mesh.V.rows();
  Eigen::SparseMatrix<double> L(n, n);
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int i = mesh.F(f, c), j = mesh.F(f, (c + 1) % 3), k = mesh.F(f, (c + 2) % 3);
      const Eigen::Vector3d u = mesh.V.row(j) - mesh.V.row(i), v = mesh.V.row(k) - mesh.V.row(i);
      const double w = 0.5 * u.dot(v) / u.cross(v).norm();
      t.emplace_back(j, k, -w);
      t.emplace_back(k, j, -w);
      t.emplace_back(j, j, w);
      t.emplace_back(k, k, w);
    }
  }
  L.setFromTriplets(t.begin(), t.end());
  const Eigen::MatrixXd delta = L * Eigen::MatrixXd(mesh.V);
  std::vector<int> slot(static_cast<std::size_t>(n), -1), free;
  for (std::size_t k = 0; k < fixed.size(); ++k) slot[static_cast<std::size_t>(fixed[k])] = static_cast<int>(k);
  std::vector<int> row(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    if (slot[static_cast<std::size_t>(i)] < 0) {
      row[static_cast<std::size_t>(i)] = static_cast<int>(free.size());
      free.push_back(i);
    }
  }
  const Eigen::Index m = static_cast<Eigen::Index>(free.size());
  std::vector<Eigen::Triplet<double>> tf;
  Eigen::MatrixXd B(m, 3);
  for (Eigen::Index r = 0; r < m; ++r) B.row(r) = delta.row(free[static_cast<std::size_t>(r)]);
  for (int k = 0; k < L.outerSize(); ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, k); it; ++it) {
      const int i = static_cast<int>(it.row()), j = static_cast<int>(it.col());
      if (row[static_cast<std::size_t>(i)] < 0) continue;
      if (row[static_cast<std::size_t>(j)] >= 0) {
        tf.emplace_back(row[static_cast<std::size_t>(i)], row[static_cast<std::size_t>(j)], it.value());
      } else {
        B.row(row[static_cast<std::size_t>(i)]) -= it.value() * targets.row(slot[static_cast<std::size_t>(j)]);
      }
    }
  }
  Eigen::SparseMatrix<double> Lff(m, m);
  Lff.setFromTriplets(tf.begin(), tf.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Lff);
  const Eigen::MatrixXd X = ldlt.solve(B);
  MatrixX3d V = mesh.V;
  for (Eigen::Index r = 0; r < m; ++r) V.row(free[static_cast<std::size_t>(r)]) = X.row(r);
  for (std::size_t k = 0; k < fixed.size(); ++k) V.row(fixed[k]) = targets.row(static_cast<Eigen::Index>(k));
  return V;
}

// The tube bent into a quarter circle of its own length: the first two rings stay, the last two
// are turned by 90° about z and placed where the bent centre line ends, as a handle dragged up and
// around. `fraction` scales the bend (1 = a quarter circle).
struct Bend {
  std::vector<int> fixed;
  MatrixX3d targets;
};

Bend bend(const Mesh& m, int around, int rings, double fraction) {
  Bend b;
  b.fixed = ring_vertices(around, {0, 1, rings - 2, rings - 1});
  b.targets = rows_of(m.V, b.fixed);
  const double length = m.V(m.V.rows() - 1, 0);
  const double angle = fraction * kPi / 2;
  const double rho = length / angle;  // bending radius keeping the centre line's length
  const Eigen::Vector3d end(rho * std::sin(angle), rho * (1.0 - std::cos(angle)), 0.0);
  const Eigen::Affine3d T = Eigen::Translation3d(end) * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) *
                            Eigen::Translation3d(-length, 0.0, 0.0);
  for (Eigen::Index k = 2 * around; k < b.targets.rows(); ++k) {
    b.targets.row(k) = (T * Eigen::Vector3d(b.targets.row(k).transpose())).transpose();
  }
  return b;
}

}  // namespace

TEST(Arap, options_validity_names_the_field) {
  std::string why;
  ArapOptions o;
  EXPECT_TRUE(o.is_valid(&why));
  o.max_iterations = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("max_iterations"), std::string::npos);
  o = {};
  o.tolerance = -1.0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("tolerance"), std::string::npos);
  o.tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.is_valid(nullptr));
}

TEST(Arap, identity_targets_return_the_rest_pose) {
  const Mesh m = tube(12, 21, 0.25, 2.0);
  const std::vector<int> fixed = ring_vertices(12, {0});
  ArapSolver solver(m, fixed);
  const ArapSolver::Result r = solver.solve(rows_of(m.V, fixed));
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.energy, 1e-20);
  EXPECT_LT((r.V - m.V).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Arap, rigid_motion_of_the_fixed_vertices_is_reproduced) {
  const Mesh m = tube(12, 21, 0.25, 2.0);
  const std::vector<int> fixed = ring_vertices(12, {0, 20});
  const Eigen::Affine3d T = Eigen::Translation3d(0.3, -0.2, 0.5) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  const MatrixX3d expected = transformed(m.V, T);
  ArapOptions options;
  options.max_iterations = 500;
  options.tolerance = 1e-14;
  ArapSolver solver(m, fixed, options);
  const ArapSolver::Result r = solver.solve(rows_of(expected, fixed));
  EXPECT_LT(r.energy, 1e-14);
  EXPECT_LT((r.V - expected).cwiseAbs().maxCoeff(), 1e-6);
  for (int v : fixed) EXPECT_EQ(r.V.row(v), expected.row(v));  // exactly at their targets
}

TEST(Arap, bent_bar_keeps_edge_lengths_better_than_laplacian_editing) {
  const int around = 12, rings = 41;
  const Mesh m = tube(around, rings, 0.25, 4.0);
  const Bend b = bend(m, around, rings, 1.0);
  ArapOptions options;
  options.max_iterations = 100;
  ArapSolver solver(m, b.fixed, options);
  const ArapSolver::Result r = solver.solve(b.targets);
  const double arap = mean_edge_strain(m, r.V);
  const double linear = mean_edge_strain(m, laplacian_editing(m, b.fixed, b.targets));
  RecordProperty("arap_mean_edge_strain", std::to_string(arap));
  RecordProperty("laplacian_mean_edge_strain", std::to_string(linear));
  EXPECT_LT(arap, 0.5 * linear) << "ARAP " << arap << " vs Laplacian " << linear;
  EXPECT_GT(r.iterations, 1);
  EXPECT_TRUE(r.V.allFinite());
}

TEST(Arap, energy_does_not_increase_with_iterations) {
  const int around = 10, rings = 31;
  const Mesh m = tube(around, rings, 0.25, 3.0);
  const Bend b = bend(m, around, rings, 1.0);
  double previous = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 8; ++k) {
    ArapOptions options;
    options.max_iterations = k;
    options.tolerance = 0.0;
    const ArapSolver::Result r = ArapSolver(m, b.fixed, options).solve(b.targets);
    EXPECT_EQ(r.iterations, k);
    EXPECT_LE(r.energy, previous * (1.0 + 1e-12)) << "iteration " << k;
    previous = r.energy;
  }
}

TEST(Arap, solve_positions_gives_solve_s_positions_without_the_last_energy) {
  const int around = 10, rings = 31;
  const Mesh m = tube(around, rings, 0.25, 3.0);
  const Bend b = bend(m, around, rings, 1.0);
  ArapOptions options;
  options.max_iterations = 3;
  ArapSolver solver(m, b.fixed, options);
  const ArapSolver::Result full = solver.solve(b.targets);
  const ArapSolver::Result fast = solver.solve_positions(b.targets);
  ASSERT_FALSE(full.converged);
  EXPECT_EQ(fast.V, full.V);  // bit for bit
  EXPECT_EQ(fast.iterations, 3);
  EXPECT_TRUE(std::isnan(fast.energy));
  EXPECT_FALSE(fast.converged);
  // Converged before the last iteration: the same result, energy included.
  options.max_iterations = 500;
  options.tolerance = 1e-4;
  ArapSolver patient(m, b.fixed, options);
  const ArapSolver::Result a = patient.solve(b.targets), c = patient.solve_positions(b.targets);
  ASSERT_TRUE(a.converged);
  EXPECT_EQ(c.V, a.V);
  EXPECT_EQ(c.energy, a.energy);
  EXPECT_TRUE(c.converged);
}

TEST(Arap, initial_guess_from_a_previous_solve_converges_at_once) {
  const int around = 10, rings = 31;
  const Mesh m = tube(around, rings, 0.25, 3.0);
  const Bend b = bend(m, around, rings, 1.0);
  ArapOptions options;
  options.max_iterations = 200;
  options.tolerance = 1e-10;
  ArapSolver solver(m, b.fixed, options);
  const ArapSolver::Result first = solver.solve(b.targets);
  ASSERT_TRUE(first.converged);
  const ArapSolver::Result again = solver.solve(b.targets, &first.V);
  EXPECT_TRUE(again.converged);
  EXPECT_LE(again.iterations, 2);
  EXPECT_LE(again.energy, first.energy * (1.0 + 1e-9));
}

TEST(Arap, part_without_fixed_vertices_stays_at_rest) {
  const Mesh a = tube(8, 11, 0.2, 1.0);
  const Mesh b = tube(8, 11, 0.2, 1.0, Eigen::Vector3d(0.0, 1.0, 0.0));
  Mesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  const std::vector<int> fixed = ring_vertices(8, {0, 10});
  MatrixX3d targets = rows_of(m.V, fixed);
  targets.bottomRows(8).col(1).array() += 0.4;
  ArapSolver solver(m, fixed);
  EXPECT_EQ(solver.part_count(), 2);
  EXPECT_EQ(solver.constrained_part_count(), 1);
  EXPECT_EQ(solver.free_vertex_count(), static_cast<int>(a.V.rows()) - 16);
  const ArapSolver::Result r = solver.solve(targets);
  EXPECT_GT((r.V.topRows(a.V.rows()) - a.V).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_EQ(r.V.bottomRows(b.V.rows()), b.V);
  // An initial guess does not move the unconstrained part either.
  MatrixX3d initial = m.V;
  initial.array() += 0.25;
  EXPECT_EQ(solver.solve(targets, &initial).V.bottomRows(b.V.rows()), b.V);
}

TEST(Arap, two_triangles_sharing_only_a_vertex) {
  Mesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0.2, 0, -1, 0.3;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 3, 4;
  const Eigen::Affine3d T = Eigen::Translation3d(0.1, 0.2, 0.3) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY());
  const MatrixX3d expected = transformed(m.V, T);
  const std::vector<int> fixed = {1, 2, 3};
  ArapOptions options;
  options.max_iterations = 300;
  options.tolerance = 1e-14;
  ArapSolver solver(m, fixed, options);
  EXPECT_EQ(solver.part_count(), 1);
  const ArapSolver::Result r = solver.solve(rows_of(expected, fixed));
  EXPECT_LT((r.V - expected).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Arap, fin_on_an_edge_follows_a_rotation) {
  // Three triangles on the edge 0-1 (non-manifold), one of them fixed and rotated.
  Mesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -0.5, 0.8, 0.5, -0.6, -0.7;
  m.F.resize(3, 3);
  m.F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  const Eigen::Affine3d T(Eigen::AngleAxisd(1.0, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()));
  const MatrixX3d expected = transformed(m.V, T);
  const std::vector<int> fixed = {0, 1, 2};
  ArapOptions options;
  options.max_iterations = 300;
  options.tolerance = 1e-14;
  const ArapSolver::Result r = ArapSolver(m, fixed, options).solve(rows_of(expected, fixed));
  EXPECT_TRUE(r.V.allFinite());
  EXPECT_LT((r.V - expected).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(r.energy, 1e-12);
}

TEST(Arap, degenerate_triangles_and_unreferenced_vertices_are_handled) {
  Mesh m = tube(8, 11, 0.2, 1.0);
  const Eigen::Index base = m.V.rows();
  m.V.conservativeResize(base + 2, 3);
  m.V.row(base) = m.V.row(base - 1);  // a copy of the last vertex: a zero-area triangle
  m.V.row(base + 1) << 5.0, 5.0, 5.0;  // referenced by no face
  m.F.conservativeResize(m.F.rows() + 2, 3);
  m.F.row(m.F.rows() - 2) << static_cast<int>(base - 1), static_cast<int>(base), static_cast<int>(base - 2);
  m.F.row(m.F.rows() - 1) << 0, 0, 1;  // repeats a vertex: ignored
  const std::vector<int> fixed = ring_vertices(8, {0, 10});
  MatrixX3d targets = rows_of(m.V, fixed);
  targets.bottomRows(8).col(2).array() += 0.3;
  ArapSolver solver(m, fixed);
  EXPECT_EQ(solver.part_count(), 2);
  const ArapSolver::Result r = solver.solve(targets);
  EXPECT_TRUE(r.V.allFinite());
  EXPECT_LT((r.V.row(base) - r.V.row(base - 1)).norm(), 0.05);
  EXPECT_EQ(r.V.row(base + 1), m.V.row(base + 1));
}

TEST(Arap, bad_input_is_an_input_error) {
  const Mesh m = tube(6, 5, 0.2, 1.0);
  EXPECT_THROW(ArapSolver(Mesh{}, {}), InputError);
  Mesh bad_face = m;
  bad_face.F(3, 1) = 1000;
  EXPECT_THROW(ArapSolver(bad_face, {0}), InputError);
  Mesh bad_vertex = m;
  bad_vertex.V(2, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ArapSolver(bad_vertex, {0}), InputError);
  EXPECT_THROW(ArapSolver(m, {-1}), InputError);
  EXPECT_THROW(ArapSolver(m, {static_cast<int>(m.V.rows())}), InputError);
  EXPECT_THROW(ArapSolver(m, {1, 2, 1}), InputError);
  ArapOptions options;
  options.max_iterations = 0;
  EXPECT_THROW(ArapSolver(m, {0}, options), InputError);

  ArapSolver solver(m, {0, 1});
  EXPECT_THROW(solver.solve(MatrixX3d::Zero(3, 3)), InputError);
  MatrixX3d nan_targets = rows_of(m.V, {0, 1});
  nan_targets(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(solver.solve(nan_targets), InputError);
  const MatrixX3d short_initial = MatrixX3d::Zero(2, 3);
  EXPECT_THROW(solver.solve(rows_of(m.V, {0, 1}), &short_initial), InputError);
}

TEST(Arap, same_result_for_one_and_two_threads) {
  const int around = 24, rings = 81;
  const Mesh m = tube(around, rings, 0.25, 4.0);
  const Bend b = bend(m, around, rings, 1.0);
  ArapOptions one;
  one.threads = 1;
  one.max_iterations = 10;
  ArapOptions two = one;
  two.threads = 2;
  const ArapSolver::Result r1 = ArapSolver(m, b.fixed, one).solve(b.targets);
  const ArapSolver::Result r2 = ArapSolver(m, b.fixed, two).solve(b.targets);
  EXPECT_EQ(r1.iterations, r2.iterations);
  EXPECT_EQ(r1.energy, r2.energy);
  EXPECT_EQ(r1.V, r2.V);
}
