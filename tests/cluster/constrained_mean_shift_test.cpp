#include "cohandle/cluster/constrained_mean_shift.h"

#include <stdexcept>

#include <gtest/gtest.h>

#include "cluster/blobs.h"

namespace cohandle {
namespace {

Eigen::MatrixXd two_centres() {
  Eigen::MatrixXd c(2, 3);
  c << 0.0, 0.0, 0.0, 1.0, 0.5, 0.0;
  return c;
}

MeanShiftOptions narrow() {
  MeanShiftOptions o;
  o.bandwidth = 0.15;
  return o;
}

TEST(MeanShift, separates_two_blobs) {
  const Eigen::MatrixXd X = test::gaussian_blobs(two_centres(), 30, 0.05);
  const MeanShiftResult r = constrained_mean_shift(X, test::singleton_groups(X.rows()), narrow(), 2);
  EXPECT_EQ(r.cluster_count, 2);
  EXPECT_TRUE(test::matches_blobs(r.label, 30));
  EXPECT_TRUE(r.converged);
  ASSERT_EQ(r.modes.rows(), 2);
  EXPECT_LT((r.modes.row(0) - two_centres().row(0)).norm(), 0.05);
  EXPECT_LT((r.modes.row(1) - two_centres().row(1)).norm(), 0.05);
  EXPECT_EQ(r.label[0], 0);  // ids in order of first appearance
}

TEST(MeanShift, must_link_groups_stay_together) {
  const Eigen::MatrixXd X = test::gaussian_blobs(two_centres(), 30, 0.05);
  std::vector<int> group = test::singleton_groups(X.rows());
  group[45] = group[3];  // one point of the second blob is linked to one of the first
  const MeanShiftResult r = constrained_mean_shift(X, group, narrow(), 1);
  EXPECT_EQ(r.label[45], r.label[3]);
}

TEST(MeanShift, a_group_joins_the_modes_its_members_reach) {
  // Point 0 sits alone; its group holds a point next to a dense blob, so the lone point's
  // mode and the blob's become one cluster; without the link they stay two.
  Eigen::MatrixXd X(5, 1);
  X << 0.0, 0.9, 1.0, 1.0, 1.1;
  std::vector<int> group = {0, 0, 1, 2, 3};
  MeanShiftOptions o;
  o.bandwidth = 0.3;
  o.neighbourhood_radius = 0.2;
  const MeanShiftResult r = constrained_mean_shift(X, group, o, 1);
  EXPECT_EQ(r.cluster_count, 1);
  std::vector<int> apart = {0, 1, 2, 3, 4};
  const MeanShiftResult s = constrained_mean_shift(X, apart, o, 1);
  EXPECT_EQ(s.cluster_count, 2);
  EXPECT_NE(s.label[0], s.label[1]);
}

TEST(MeanShift, neighbourhood_grows_to_whole_groups) {
  // P = 0 reaches only Q = 0.39 within the radius; Q's group also holds R, in a blob at 1. With
  // the group in N(P), R pulls P's shift over to the blob; without it P stops between P and Q.
  Eigen::MatrixXd X(6, 1);
  X << 0.0, 0.39, 1.0, 1.0, 1.02, 0.98;
  MeanShiftOptions o;
  o.bandwidth = 1.0;
  o.neighbourhood_radius = 0.4;
  o.merge_radius = 0.05;
  const MeanShiftResult linked = constrained_mean_shift(X, {0, 1, 1, 2, 3, 4}, o, 1);
  const MeanShiftResult apart = constrained_mean_shift(X, {0, 1, 2, 3, 4, 5}, o, 1);
  EXPECT_NEAR(apart.end_points(0, 0), 0.195, 0.01);
  EXPECT_GT(linked.end_points(0, 0), 0.8);
  EXPECT_EQ(linked.cluster_count, 1);
  EXPECT_EQ(apart.cluster_count, 2);
}

TEST(MeanShift, same_result_for_any_thread_count) {
  const Eigen::MatrixXd X = test::gaussian_blobs(two_centres(), 25, 0.1, 11);
  const auto g = test::singleton_groups(X.rows());
  const MeanShiftResult a = constrained_mean_shift(X, g, narrow(), 1);
  const MeanShiftResult b = constrained_mean_shift(X, g, narrow(), 4);
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.modes, b.modes);
  EXPECT_EQ(a.end_points, b.end_points);
}

TEST(MeanShift, degenerate_input_gives_valid_clusters) {
  const MeanShiftResult empty = constrained_mean_shift(Eigen::MatrixXd(0, 15), {}, MeanShiftOptions(), 1);
  EXPECT_EQ(empty.cluster_count, 0);
  Eigen::MatrixXd same = Eigen::MatrixXd::Constant(6, 15, 0.3);
  const MeanShiftResult r = constrained_mean_shift(same, test::singleton_groups(6), MeanShiftOptions(), 1);
  EXPECT_EQ(r.cluster_count, 1);
  EXPECT_TRUE(r.modes.allFinite());
  const MeanShiftResult one = constrained_mean_shift(Eigen::MatrixXd::Ones(1, 15), {4}, MeanShiftOptions(), 1);
  EXPECT_EQ(one.label, std::vector<int>{0});
  // Points far beyond the kernel's reach of each other never underflow into NaN.
  Eigen::MatrixXd far(2, 1);
  far << 0.0, 1e3;
  const MeanShiftResult f = constrained_mean_shift(far, {0, 0}, MeanShiftOptions(), 1);
  EXPECT_TRUE(f.modes.allFinite());
  EXPECT_EQ(f.cluster_count, 1);
}

TEST(MeanShift, rejects_invalid_options) {
  MeanShiftOptions o;
  o.bandwidth = 0.0;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("bandwidth"), std::string::npos);
  EXPECT_THROW(constrained_mean_shift(Eigen::MatrixXd::Zero(2, 2), {0, 1}, o, 1), std::invalid_argument);
  EXPECT_THROW(constrained_mean_shift(Eigen::MatrixXd::Zero(2, 2), {0}, MeanShiftOptions(), 1), std::invalid_argument);
}

}  // namespace
}  // namespace cohandle
