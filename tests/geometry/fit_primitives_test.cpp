#include "cohandle/geometry/fit_primitives.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "cohandle/error.h"
#include "geometry/geometry_test_support.h"

using namespace cohandle;

namespace {

Mesh box_shape(const Eigen::Vector3d& center, const Eigen::Vector3d& half, const Eigen::Matrix3d& axes) {
  return box_mesh(test::make_box(center, half, axes)).mesh;
}

// Appends `extra` to `mesh` as more faces.
Mesh merged(const Mesh& mesh, const Mesh& extra) {
  Mesh out;
  out.V.resize(mesh.V.rows() + extra.V.rows(), 3);
  out.V << mesh.V, extra.V;
  out.F.resize(mesh.F.rows() + extra.F.rows(), 3);
  out.F << mesh.F, (extra.F.array() + static_cast<int>(mesh.V.rows())).matrix();
  return out;
}

}  // namespace

TEST(FitPrimitives, a_box_is_fitted_as_a_box_with_its_extents) {
  Mesh m = box_shape({0.1, 0.2, -0.3}, {0.4, 0.15, 0.25}, Eigen::Matrix3d::Identity());
  PrimitiveChoice choice = fit_primitive(test::sample_mesh(m), FitPrimitiveOptions{});
  ASSERT_EQ(choice.chosen.primitive.kind, PrimitiveKind::Box);
  ASSERT_EQ(choice.candidates.size(), 3u);
  const OrientedBox& b = choice.chosen.primitive.box;
  EXPECT_NEAR((b.center - Eigen::Vector3d(0.1, 0.2, -0.3)).norm(), 0.0, 0.01);
  // Extents along the world axes, whichever order the fit's axes are in.
  Eigen::Vector3d extent = (b.axes.cwiseAbs() * b.half_extents);
  EXPECT_NEAR(extent.x(), 0.4, 0.4 * 0.02);
  EXPECT_NEAR(extent.y(), 0.15, 0.15 * 0.02);
  EXPECT_NEAR(extent.z(), 0.25, 0.25 * 0.02);
  EXPECT_GE(choice.chosen.coverage, 0.9);
  EXPECT_LT(choice.chosen.error, 1e-3);
}

TEST(FitPrimitives, a_rotated_box_is_fitted_in_its_own_frame) {
  const Eigen::Matrix3d R = test::rotation(35.0, {1.0, 1.0, 0.3});
  Mesh m = box_shape({0, 0, 0}, {0.5, 0.2, 0.1}, R);
  PrimitiveFit fit = fit_box(test::sample_mesh(m), FitPrimitiveOptions{});
  const OrientedBox& b = fit.primitive.box;
  for (int k = 0; k < 3; ++k) EXPECT_GT(std::abs(b.axes.col(k).dot(R.col(k))), 0.999);
  EXPECT_NEAR(b.half_extents[0], 0.5, 0.01);
  EXPECT_NEAR(b.half_extents[1], 0.2, 0.004);
  EXPECT_NEAR(b.half_extents[2], 0.1, 0.002);
  EXPECT_NEAR(b.axes.determinant(), 1.0, 1e-9);
}

TEST(FitPrimitives, a_cylinder_is_fitted_as_a_cylinder_with_its_axis_radius_and_length) {
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, 0.9, -0.2)}) {
    for (double length : {0.2, 0.9}) {  // a wheel-like disc and a long rod
      Mesh m = cylinder_mesh(test::make_cylinder({0.2, 0.1, 0.0}, axis, 0.3, length), 64).mesh;
      PrimitiveChoice choice = fit_primitive(test::sample_mesh(m), FitPrimitiveOptions{});
      ASSERT_EQ(choice.chosen.primitive.kind, PrimitiveKind::Cylinder) << "length " << length;
      const Cylinder& c = choice.chosen.primitive.cylinder;
      EXPECT_GT(std::abs(c.axis.dot(axis.normalized())), 0.995);
      EXPECT_NEAR(c.radius, 0.3, 0.3 * 0.03);
      EXPECT_NEAR(c.length, length, length * 0.03);
      EXPECT_NEAR((c.center - Eigen::Vector3d(0.2, 0.1, 0.0)).norm(), 0.0, 0.01);
      EXPECT_GE(choice.chosen.coverage, 0.9);
      EXPECT_TRUE(choice.chosen.plausible);
    }
  }
}

TEST(FitPrimitives, a_sphere_is_fitted_as_a_sphere) {
  Sphere truth;
  truth.center = Eigen::Vector3d(-0.1, 0.3, 0.2);
  truth.radius = 0.35;
  Mesh m = sphere_mesh(truth, 3).mesh;
  PrimitiveChoice choice = fit_primitive(test::sample_mesh(m), FitPrimitiveOptions{});
  ASSERT_EQ(choice.chosen.primitive.kind, PrimitiveKind::Sphere);
  EXPECT_NEAR((choice.chosen.primitive.sphere.center - truth.center).norm(), 0.0, 0.005);
  EXPECT_NEAR(choice.chosen.primitive.sphere.radius, 0.35, 0.35 * 0.02);
  EXPECT_GE(choice.chosen.coverage, 0.9);
}

TEST(FitPrimitives, square_and_elongated_sections_are_not_round) {
  // A cube: its cylinders have square sections, its sphere normals do not point radially.
  Mesh cube = box_shape({0, 0, 0}, {0.3, 0.3, 0.3}, Eigen::Matrix3d::Identity());
  SurfaceSamples s = test::sample_mesh(cube);
  EXPECT_FALSE(fit_cylinder(s, FitPrimitiveOptions{}).plausible);
  EXPECT_FALSE(fit_sphere(s, FitPrimitiveOptions{}).plausible);
  EXPECT_EQ(fit_primitive(s, FitPrimitiveOptions{}).chosen.primitive.kind, PrimitiveKind::Box);
  // An elliptic cylinder (a round one squashed 1.6 : 1).
  Mesh ellipse = cylinder_mesh(test::make_cylinder({0, 0, 0}, {0, 0, 1}, 0.3, 0.5), 64).mesh;
  ellipse.V.col(0) *= 1.6;
  PrimitiveFit fit = fit_cylinder(test::sample_mesh(ellipse), FitPrimitiveOptions{});
  EXPECT_FALSE(fit.plausible);
  EXPECT_FALSE(fit.note.empty());
}

TEST(FitPrimitives, coverage_lets_the_box_ignore_a_small_outlier) {
  Mesh m = box_shape({0, 0, 0}, {0.5, 0.3, 0.2}, Eigen::Matrix3d::Identity());
  // A small plate far above the box: 1 % of the total area.
  const double area = 8.0 * (0.5 * 0.3 + 0.5 * 0.2 + 0.3 * 0.2);
  const double side = std::sqrt(0.01 * area / 2.0);
  Mesh plate = box_shape({0, 1.5, 0}, {side / 2, 1e-4, side / 2}, Eigen::Matrix3d::Identity());
  SurfaceSamples s = test::sample_mesh(merged(m, plate), 4000);
  PrimitiveFit fit = fit_box(s, FitPrimitiveOptions{});
  Eigen::Vector3d extent = fit.primitive.box.axes.cwiseAbs() * fit.primitive.box.half_extents;
  EXPECT_NEAR(extent.y(), 0.3, 0.02);
  EXPECT_GE(fit.coverage, 0.9);
  // Covering everything brings the plate in.
  FitPrimitiveOptions all;
  all.coverage = 1.0;
  PrimitiveFit full = fit_box(s, all);
  EXPECT_DOUBLE_EQ(full.coverage, 1.0);
  EXPECT_GT((full.primitive.box.axes.cwiseAbs() * full.primitive.box.half_extents).y(), 0.8);
}

TEST(FitPrimitives, a_flat_segment_still_gets_a_box_with_thickness) {
  Mesh square;
  square.V.resize(4, 3);
  square.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  square.F.resize(2, 3);
  square.F << 0, 1, 2, 0, 2, 3;
  PrimitiveChoice choice = fit_primitive(test::sample_mesh(square), FitPrimitiveOptions{});
  ASSERT_EQ(choice.chosen.primitive.kind, PrimitiveKind::Box);
  EXPECT_NEAR(choice.chosen.primitive.box.half_extents.minCoeff(), 0.5 * 0.01 * std::sqrt(2.0), 1e-3);
  EXPECT_GE(choice.chosen.coverage, 0.9);
}

TEST(FitPrimitives, only_the_listed_kinds_are_tried) {
  Mesh m = box_shape({0, 0, 0}, {0.5, 0.3, 0.2}, Eigen::Matrix3d::Identity());
  FitPrimitiveOptions options;
  options.kinds = {PrimitiveKind::Sphere};
  PrimitiveChoice choice = fit_primitive(test::sample_mesh(m), options);
  ASSERT_EQ(choice.candidates.size(), 1u);
  EXPECT_EQ(choice.chosen.primitive.kind, PrimitiveKind::Sphere);
  EXPECT_FALSE(choice.chosen.plausible);
  EXPECT_GE(choice.chosen.coverage, 0.9);
}

TEST(FitPrimitives, options_are_checked_and_degenerate_samples_refused) {
  FitPrimitiveOptions bad;
  bad.coverage = 0.3;
  std::string why;
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_NE(why.find("coverage"), std::string::npos);
  bad = FitPrimitiveOptions{};
  bad.kinds = {PrimitiveKind::Box, PrimitiveKind::Box};
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_THROW(fit_box(SurfaceSamples{}, bad), std::invalid_argument);

  SurfaceSamples line;
  line.points.resize(10, 3);
  line.normals = MatrixX3d::Zero(10, 3);
  for (int i = 0; i < 10; ++i) line.points.row(i) << i * 0.1, i * 0.2, 0.0;
  EXPECT_THROW(fit_primitive(line, FitPrimitiveOptions{}), NumericalError);
  EXPECT_EQ(primitive_kind_from_string("cylinder"), PrimitiveKind::Cylinder);
  EXPECT_FALSE(primitive_kind_from_string("cone"));
}
