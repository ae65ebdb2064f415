// Hausdorff distance (HS19 Eq. 1), the adaptive threshold D (Eq. 2) and sub-surface clusters.
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "cohandle/cluster/hausdorff_distance.h"
#include "cohandle/cluster/hausdorff_subclusters.h"

namespace cohandle {
namespace {

MatrixX3d points(std::initializer_list<std::initializer_list<double>> rows) {
  MatrixX3d P(static_cast<Eigen::Index>(rows.size()), 3);
  Eigen::Index i = 0;
  for (const auto& r : rows) {
    Eigen::Index k = 0;
    for (double v : r) P(i, k++) = v;
    ++i;
  }
  return P;
}

double brute_directed(const MatrixX3d& A, const MatrixX3d& B) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < B.rows(); ++j) best = std::min(best, (A.row(i) - B.row(j)).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

// A grid of n x n points on the square [0, 1]^2 at height z.
MatrixX3d square(int n, double z, double shift = 0.0) {
  MatrixX3d P(n * n, 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) P.row(i * n + j) << shift + i / (n - 1.0), j / (n - 1.0), z;
  }
  return P;
}

TEST(HausdorffDistance, of_known_point_sets) {
  const MatrixX3d A = points({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}});
  const MatrixX3d B = points({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {7, 0, 0}});
  const HausdorffDistance d = hausdorff_distance(A, B);
  EXPECT_DOUBLE_EQ(d.forward, 0.0);   // every point of A is in B
  EXPECT_DOUBLE_EQ(d.backward, 4.0);  // (7, 0, 0) is 4 from (3, 0, 0)
  EXPECT_DOUBLE_EQ(d.symmetric, 4.0);
  EXPECT_DOUBLE_EQ(hausdorff_distance(B, A).symmetric, 4.0);

  // Two parallel unit squares 0.5 apart, one shifted by 0.25 along x.
  const HausdorffDistance s = hausdorff_distance(square(5, 0.0), square(5, 0.5, 0.25));
  EXPECT_NEAR(s.symmetric, std::hypot(0.5, 0.25), 1e-12);
  EXPECT_DOUBLE_EQ(hausdorff_distance(square(4, 1.0), square(4, 1.0)).symmetric, 0.0);
}

TEST(HausdorffDistance, early_exit_is_exact) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    MatrixX3d A(30 + trial, 3), B(45 - trial, 3);
    for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
    for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = g(rng) + 0.1 * trial;
    EXPECT_DOUBLE_EQ(directed_hausdorff(A, B), brute_directed(A, B));
    EXPECT_DOUBLE_EQ(directed_hausdorff(B, A), brute_directed(B, A));
  }
}

TEST(HausdorffDistance, rejects_empty_sets) {
  EXPECT_THROW(directed_hausdorff(MatrixX3d(0, 3), square(3, 0.0)), std::invalid_argument);
  EXPECT_THROW(hausdorff_distance(square(3, 0.0), MatrixX3d(0, 3)), std::invalid_argument);
}

TEST(HausdorffThreshold, follows_eq_2_over_the_other_surfaces) {
  Eigen::MatrixXd h(3, 3);
  h << 0, 1, 4,  //
      2, 0, 8,   //
      3, 5, 0;
  const Eigen::VectorXd D = hausdorff_thresholds(h);
  // D_0 = (max(1,4) + min(1,4) + max(2,3) + min(2,3)) / 4
  EXPECT_DOUBLE_EQ(D[0], (4 + 1 + 3 + 2) / 4.0);
  EXPECT_DOUBLE_EQ(D[1], (8 + 2 + 5 + 1) / 4.0);
  EXPECT_DOUBLE_EQ(D[2], (5 + 3 + 8 + 4) / 4.0);
  EXPECT_DOUBLE_EQ(hausdorff_thresholds(Eigen::MatrixXd::Zero(1, 1))[0], 0.0);
  EXPECT_THROW(hausdorff_thresholds(Eigen::MatrixXd::Zero(2, 3)), std::invalid_argument);
}

TEST(HausdorffSubclusters, join_near_surfaces_and_keep_far_ones_apart) {
  // Two near copies of a square at z = 0, two at z = 1, one at z = 2. D_i is about half way
  // between a surface's nearest and farthest neighbour, and a pair must pass both its D's.
  const std::vector<MatrixX3d> S = {square(4, 0.0), square(4, 1.0), square(4, 0.02, 0.01), square(4, 2.0),
                                    square(4, 1.01)};
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(5, 5);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      if (i != j) h(i, j) = directed_hausdorff(S[static_cast<std::size_t>(i)], S[static_cast<std::size_t>(j)]);
    }
  }
  EXPECT_EQ(hausdorff_subclusters(h), (std::vector<int>{0, 1, 0, 2, 1}));
  // A tiny threshold scale separates everything.
  EXPECT_EQ(hausdorff_subclusters(h, 1e-6), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_THROW(hausdorff_subclusters(h, 0.0), std::invalid_argument);
}

TEST(HausdorffSubclusters, identical_or_single_surfaces) {
  // All distances 0: D = 0 and H < D never holds, so identical surfaces stay apart here; the
  // mean shift that follows joins them by their equal features.
  EXPECT_EQ(hausdorff_subclusters(Eigen::MatrixXd::Zero(3, 3)), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(hausdorff_subclusters(Eigen::MatrixXd::Zero(1, 1)), (std::vector<int>{0}));
  EXPECT_TRUE(hausdorff_subclusters(Eigen::MatrixXd(0, 0)).empty());
}

}  // namespace
}  // namespace cohandle
