#include "cohandle/geometry/pca.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "geometry/geometry_test_support.h"

using namespace cohandle;

TEST(Pca, finds_the_axes_of_a_rotated_box_in_sigma_order) {
  const Eigen::Matrix3d R = test::rotation(30.0, {1.0, 2.0, 3.0});
  Mesh box = box_mesh(test::make_box({0.5, -1.0, 2.0}, {3.0, 1.0, 0.3}, R)).mesh;
  Pca p = pca(test::sample_mesh(box, 5000).points);
  EXPECT_GT(p.sigma[0], p.sigma[1]);
  EXPECT_GT(p.sigma[1], p.sigma[2]);
  EXPECT_GT(p.sigma[2], 0.0);
  for (int k = 0; k < 3; ++k) EXPECT_GT(std::abs(p.axes.col(k).dot(R.col(k))), 0.99) << "axis " << k;
  EXPECT_NEAR(p.axes.determinant(), 1.0, 1e-9);
  EXPECT_NEAR((p.mean - Eigen::Vector3d(0.5, -1.0, 2.0)).norm(), 0.0, 0.05);
}

TEST(Pca, weights_move_the_mean_and_are_checked) {
  MatrixX3d pts(3, 3);
  pts << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Pca p = pca(pts, {1.0, 2.0, 1.0});
  EXPECT_NEAR(p.mean.x(), 0.5, 1e-12);
  EXPECT_NEAR(p.mean.y(), 0.25, 1e-12);
  EXPECT_NEAR(p.sigma[2], 0.0, 1e-12);
  EXPECT_THROW(pca(pts, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(pca(pts, {1.0, -2.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(pca(pts, {0.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(pca(MatrixX3d(0, 3)), std::invalid_argument);
}
