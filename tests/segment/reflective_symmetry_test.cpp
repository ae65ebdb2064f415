#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/segment/components_creases.h"
#include "cohandle/segment/reflective_symmetry.h"
#include "segment_fixtures.h"

using namespace cohandle;
using cohandle::test::MeshBuilder;

namespace {

// A block with a tower on top of one end, at x > 0, and its mirror image at x < 0: symmetric
// about x = 0 only.
Mesh mirrored_pair() {
  MeshBuilder b;
  b.box({0.3, 0, 0}, {1.3, 1, 2});
  b.box({0.3, 1, 1.2}, {1.3, 2.5, 1.9});
  b.mirror_x();
  return b.mesh();
}

}  // namespace

TEST(ReflectiveSymmetry, finds_the_mirror_plane_of_a_model_mirrored_about_x) {
  const Mesh mesh = mirrored_pair();
  const ReflectiveSymmetry s = find_reflective_symmetry(mesh, {});
  ASSERT_TRUE(s.symmetric());
  const ReflectionPlane& best = s.candidates[s.best];
  EXPECT_EQ(best.axis, 0);
  EXPECT_LT(best.score, 1e-6);
  EXPECT_NEAR(best.point.x(), 0.0, 1e-9);
  for (const ReflectionPlane& plane : s.candidates) {
    if (plane.axis != 0) {
      EXPECT_GT(plane.score, SymmetryOptions{}.tolerance) << "axis " << plane.axis;
    }
  }
}

TEST(ReflectiveSymmetry, a_model_without_symmetry_has_no_plane) {
  MeshBuilder b;
  b.box({0, 0, 0}, {1, 1, 1});
  b.box({1.5, 0, 0}, {3.5, 0.5, 0.5});
  b.box({0, 2, 1.5}, {0.4, 3, 3});
  const ReflectiveSymmetry s = find_reflective_symmetry(b.mesh(), {});
  EXPECT_FALSE(s.symmetric());
  EXPECT_EQ(s.candidates.size(), 6u);
}

TEST(ReflectiveSymmetry, tests_principal_axes_when_asked) {
  SymmetryOptions o;
  o.pca_axes = true;
  const ReflectiveSymmetry s = find_reflective_symmetry(mirrored_pair(), o);
  EXPECT_EQ(s.candidates.size(), 9u);
  ASSERT_TRUE(s.symmetric());
  EXPECT_NEAR(std::abs(s.candidates[s.best].normal.x()), 1.0, 1e-6);
}

TEST(ReflectiveSymmetry, pairs_mirrored_segments_positive_side_first) {
  const Mesh mesh = mirrored_pair();
  const ComponentsCreasesResult parts = segment_components_creases(mesh, {});
  ASSERT_EQ(parts.segment_count, 4);
  const ReflectiveSymmetry s = find_reflective_symmetry(mesh, {});
  ASSERT_TRUE(s.symmetric());
  const auto pairs = symmetric_segment_pairs(mesh, parts.face_segment, parts.segment_count, s.candidates[s.best],
                                             SymmetryOptions{}.tolerance);
  // Segments in face order: block (+x), tower (+x), mirrored block, mirrored tower.
  EXPECT_EQ(pairs, (std::vector<std::pair<int, int>>{{0, 2}, {1, 3}}));
  // About z, nothing matches.
  ReflectionPlane z;
  z.normal = Eigen::Vector3d::UnitZ();
  z.point = Eigen::Vector3d(0, 0, 1);
  EXPECT_TRUE(symmetric_segment_pairs(mesh, parts.face_segment, parts.segment_count, z, 0.01).empty());
}

TEST(ReflectiveSymmetry, reflect_is_an_involution) {
  ReflectionPlane plane;
  plane.normal = Eigen::Vector3d(1, 2, 2).normalized();
  plane.point = Eigen::Vector3d(0.5, -1, 3);
  const Eigen::Vector3d p(0.3, 0.7, -2);
  EXPECT_LT((reflect(reflect(p, plane), plane) - p).norm(), 1e-12);
  EXPECT_NEAR((reflect(p, plane) - plane.point).dot(plane.normal), -(p - plane.point).dot(plane.normal), 1e-12);
}

TEST(ReflectiveSymmetry, rejects_meshes_without_area_and_invalid_options) {
  Mesh flat;
  flat.V = MatrixX3d::Zero(3, 3);
  flat.F.resize(1, 3);
  flat.F << 0, 1, 2;
  EXPECT_THROW(find_reflective_symmetry(flat, {}), InputError);
  SymmetryOptions o;
  o.tolerance = 0;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("tolerance"), std::string::npos);
  EXPECT_THROW(find_reflective_symmetry(mirrored_pair(), o), std::invalid_argument);
}
