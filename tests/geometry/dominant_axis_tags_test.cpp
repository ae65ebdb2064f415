#include "cohandle/geometry/dominant_axis_tags.h"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>

#include "geometry/geometry_test_support.h"

using namespace cohandle;

TEST(DominantAxisTags, tags_axis_aligned_normals_by_their_axis) {
  std::vector<std::string> tags = dominant_axis_tags(
      {Eigen::Vector3d(0.1, 0.9, 0.0), Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(-1, 0.2, 0.1)});
  EXPECT_EQ(tags, (std::vector<std::string>{"+y", "-z", "-x"}));
}

TEST(DominantAxisTags, two_normals_on_one_axis_take_their_next_component) {
  // A box rotated by 45° about y (plus a little): two faces lean mostly towards +x.
  const Eigen::Matrix3d R = test::rotation(44.0, Eigen::Vector3d::UnitY());
  std::vector<Eigen::Vector3d> normals;
  for (int k = 0; k < 3; ++k) {
    normals.push_back(R.col(k));
    normals.push_back(-R.col(k));
  }
  std::vector<std::string> tags = dominant_axis_tags(normals);
  std::set<std::string> unique(tags.begin(), tags.end());
  EXPECT_EQ(unique.size(), 6u);
  EXPECT_EQ(tags[2], "+y");
  EXPECT_EQ(tags[3], "-y");
  // Each tag is the normal's largest or second-largest signed component.
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const int axis = tags[i][1] - 'x';
    const double sign = tags[i][0] == '+' ? 1.0 : -1.0;
    EXPECT_GT(sign * normals[i][axis], 0.5) << tags[i];
  }
}

TEST(DominantAxisTags, refuses_more_than_six_normals) {
  EXPECT_THROW(dominant_axis_tags(std::vector<Eigen::Vector3d>(7, Eigen::Vector3d::UnitX())), std::invalid_argument);
}
