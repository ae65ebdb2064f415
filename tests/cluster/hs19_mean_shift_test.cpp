// Mean shift with HS19's kernel (Eq. 4) and must-link groups.
#include <random>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "cohandle/cluster/hs19_mean_shift.h"

namespace cohandle {
namespace {

// Three tight blobs of 10 points in 4-D, centres 2 apart.
Eigen::MatrixXd three_blobs(unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 0.03);
  Eigen::MatrixXd X(30, 4);
  for (int i = 0; i < 30; ++i) {
    for (int k = 0; k < 4; ++k) X(i, k) = g(rng) + (k == i % 3 ? 2.0 : 0.0);
  }
  return X;
}

std::vector<int> singletons(Eigen::Index n) {
  std::vector<int> g(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = static_cast<int>(i);
  return g;
}

TEST(Hs19MeanShift, separates_blobs_with_either_kernel) {
  const Eigen::MatrixXd X = three_blobs(3);
  for (Hs19Kernel kernel : {Hs19Kernel::Exponential, Hs19Kernel::Gaussian}) {
    Hs19MeanShiftOptions o;
    o.kernel = kernel;
    const MeanShiftResult r = hs19_mean_shift(X, singletons(X.rows()), o, 2);
    EXPECT_EQ(r.cluster_count, 3);
    EXPECT_TRUE(r.converged);
    for (int i = 0; i < 30; ++i) EXPECT_EQ(r.label[static_cast<std::size_t>(i)], r.label[static_cast<std::size_t>(i % 3)]);
    EXPECT_EQ(r.label[0], 0);
    EXPECT_EQ(r.label[1], 1);
    EXPECT_EQ(r.label[2], 2);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.modes(c, c), 2.0, 0.05);
  }
}

TEST(Hs19MeanShift, groups_stay_whole_and_join_what_they_touch) {
  const Eigen::MatrixXd X = three_blobs(5);
  std::vector<int> group = singletons(X.rows());
  group[1] = group[0];  // a member of blob 1 must go with blob 0
  const MeanShiftResult r = hs19_mean_shift(X, group, Hs19MeanShiftOptions(), 1);
  EXPECT_EQ(r.label[0], r.label[1]);
  EXPECT_EQ(r.cluster_count, 2);
  std::set<int> ids(r.label.begin(), r.label.end());
  EXPECT_EQ(ids.size(), 2u);
}

TEST(Hs19MeanShift, same_result_for_any_thread_count) {
  const Eigen::MatrixXd X = three_blobs(9);
  const MeanShiftResult a = hs19_mean_shift(X, singletons(X.rows()), Hs19MeanShiftOptions(), 1);
  const MeanShiftResult b = hs19_mean_shift(X, singletons(X.rows()), Hs19MeanShiftOptions(), 4);
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.end_points, b.end_points);
}

TEST(Hs19MeanShift, degenerate_and_invalid_input) {
  const MeanShiftResult empty = hs19_mean_shift(Eigen::MatrixXd(0, 15), {}, Hs19MeanShiftOptions(), 1);
  EXPECT_EQ(empty.cluster_count, 0);
  const MeanShiftResult same = hs19_mean_shift(Eigen::MatrixXd::Constant(5, 15, 0.3), singletons(5), Hs19MeanShiftOptions(), 1);
  EXPECT_EQ(same.cluster_count, 1);
  EXPECT_TRUE(same.end_points.allFinite());
  // Points far beyond the kernel's range cannot underflow it to 0 / 0.
  Eigen::MatrixXd far(2, 1);
  far << 0.0, 1e4;
  Hs19MeanShiftOptions wide;
  wide.neighbourhood_radius = 2e4;
  wide.bandwidth = 1e-3;
  const MeanShiftResult r = hs19_mean_shift(far, singletons(2), wide, 1);
  EXPECT_TRUE(r.end_points.allFinite());
  EXPECT_EQ(r.cluster_count, 2);

  Hs19MeanShiftOptions bad;
  bad.bandwidth = 0.0;
  std::string why;
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_NE(why.find("bandwidth"), std::string::npos);
  EXPECT_THROW(hs19_mean_shift(far, singletons(2), bad, 1), std::invalid_argument);
  EXPECT_THROW(hs19_mean_shift(far, {0}, Hs19MeanShiftOptions(), 1), std::invalid_argument);
}

}  // namespace
}  // namespace cohandle
