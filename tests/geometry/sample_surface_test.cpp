#include "cohandle/geometry/sample_surface.h"

#include <gtest/gtest.h>

#include <stdexcept>

using namespace cohandle;

namespace {

// Two triangles in z = 0 with areas 0.5 and 1.5, and one degenerate triangle.
Mesh two_triangles() {
  Mesh m;
  m.V.resize(7, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0,  //
      2, 0, 0, 5, 0, 0, 2, 1, 0,     //
      9, 9, 9;
  m.F.resize(3, 3);
  m.F << 0, 1, 2, 3, 4, 5, 6, 6, 6;
  return m;
}

}  // namespace

TEST(SampleSurface, samples_lie_on_their_faces_with_their_normals) {
  Mesh m = two_triangles();
  SurfaceSamples s = sample_surface(m.V, m.F, {0, 1, 2}, 500, 3);
  ASSERT_EQ(s.points.rows(), 500);
  for (Eigen::Index i = 0; i < s.points.rows(); ++i) {
    const int f = s.faces[static_cast<std::size_t>(i)];
    ASSERT_NE(f, 2) << "a zero-area face was sampled";
    EXPECT_NEAR(s.points(i, 2), 0.0, 1e-12);
    EXPECT_NEAR(s.normals(i, 2), 1.0, 1e-12);
    const double x = s.points(i, 0) - (f == 0 ? 0.0 : 2.0);
    const double y = s.points(i, 1);
    const double width = f == 0 ? 1.0 : 3.0;
    EXPECT_GE(x, -1e-12);
    EXPECT_GE(y, -1e-12);
    EXPECT_LE(x / width + y, 1.0 + 1e-12);
  }
}

TEST(SampleSurface, faces_are_picked_in_proportion_to_their_area) {
  Mesh m = two_triangles();
  SurfaceSamples s = sample_surface(m.V, m.F, {0, 1}, 8000, 11);
  int on_small = 0;
  for (int f : s.faces) on_small += f == 0 ? 1 : 0;
  EXPECT_NEAR(on_small / 8000.0, 0.25, 0.02);
}

TEST(SampleSurface, same_seed_same_points_other_seed_other_points) {
  Mesh m = two_triangles();
  SurfaceSamples a = sample_surface(m.V, m.F, {0, 1}, 100, 5);
  SurfaceSamples b = sample_surface(m.V, m.F, {0, 1}, 100, 5);
  SurfaceSamples c = sample_surface(m.V, m.F, {0, 1}, 100, 6);
  EXPECT_EQ(a.points, b.points);
  EXPECT_NE(a.points, c.points);
}

TEST(SampleSurface, rejects_faces_without_area_and_bad_indices) {
  Mesh m = two_triangles();
  EXPECT_THROW(sample_surface(m.V, m.F, {2}, 10, 1), std::invalid_argument);
  EXPECT_THROW(sample_surface(m.V, m.F, {}, 10, 1), std::invalid_argument);
  EXPECT_THROW(sample_surface(m.V, m.F, {3}, 10, 1), std::invalid_argument);
  EXPECT_THROW(sample_surface(m.V, m.F, {0}, 0, 1), std::invalid_argument);
  EXPECT_DOUBLE_EQ(faces_area(m.V, m.F, {0, 1, 2}), 2.0);
}
