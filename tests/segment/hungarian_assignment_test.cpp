#include <gtest/gtest.h>

#include "cohandle/segment/hungarian_assignment.h"

using namespace cohandle;

TEST(HungarianAssignment, finds_the_minimum_cost_matching) {
  Eigen::MatrixXd cost(3, 3);
  cost << 4, 1, 3,  //
      2, 0, 5,      //
      3, 2, 2;
  // Greedy would take (1,1) = 0 and end at 0 + 4 + 2 or worse; the optimum is 1 + 2 + 2 = 5.
  EXPECT_EQ(hungarian_assignment(cost), (std::vector<int>{1, 0, 2}));
}

TEST(HungarianAssignment, handles_rectangular_costs) {
  Eigen::MatrixXd wide(2, 3);
  wide << 5, 1, 9,  //
      1, 2, 9;
  EXPECT_EQ(hungarian_assignment(wide), (std::vector<int>{1, 0}));
  Eigen::MatrixXd tall = wide.transpose();
  EXPECT_EQ(hungarian_assignment(tall), (std::vector<int>{1, 0, -1}));
  EXPECT_TRUE(hungarian_assignment(Eigen::MatrixXd(0, 4)).empty());
}

TEST(HungarianAssignment, rejects_non_finite_costs) {
  Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(2, 2);
  cost(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(hungarian_assignment(cost), std::invalid_argument);
}
