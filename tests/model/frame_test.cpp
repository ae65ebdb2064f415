#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/model/shape.h"

using namespace cohandle;

namespace {

Mesh box_corners(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Mesh mesh;
  mesh.V.resize(2, 3);
  mesh.V.row(0) = lo.transpose();
  mesh.V.row(1) = hi.transpose();
  return mesh;
}

}  // namespace

TEST(Frame, normalize_centres_the_box_and_makes_the_diagonal_one) {
  Mesh mesh = box_corners({1, 2, 3}, {4, 6, 3});
  mesh.V.conservativeResize(3, 3);
  mesh.V.row(2) << 2, 5, 3;
  const Frame frame = normalize(mesh);
  EXPECT_NEAR(frame.scale, 5.0, 1e-12);
  EXPECT_TRUE(frame.translation.isApprox(Eigen::Vector3d(2.5, 4, 3)));
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  EXPECT_NEAR((hi - lo).norm(), 1.0, 1e-12);
  EXPECT_NEAR((lo + hi).norm(), 0.0, 1e-12);
}

TEST(Frame, to_original_inverts_normalize) {
  Mesh mesh = box_corners({-3, 0.5, 7}, {10, 2, 9});
  const MatrixX3d before = mesh.V;
  const Frame frame = normalize(mesh);
  EXPECT_TRUE(to_original(mesh.V, frame).isApprox(before, 1e-12));
}

TEST(Frame, normalize_rejects_meshes_without_extent) {
  Mesh empty;
  EXPECT_THROW(normalize(empty), InputError);
  Mesh point = box_corners({1, 1, 1}, {1, 1, 1});
  EXPECT_THROW(normalize(point), InputError);
}
