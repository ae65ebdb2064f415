#include "cohandle/geometry/primitive_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "cohandle/geometry/check_closed_volume.h"
#include "geometry/geometry_test_support.h"

using namespace cohandle;

namespace {

const double kPi = std::acos(-1.0);

// Every triangle's normal agrees with its part's normal (planar parts) or points away from the
// axis / centre (radial parts).
void expect_parts_outward(const Primitive& primitive, const PrimitiveMesh& pm) {
  ASSERT_EQ(pm.face_part.size(), static_cast<std::size_t>(pm.mesh.F.rows()));
  for (Eigen::Index f = 0; f < pm.mesh.F.rows(); ++f) {
    Eigen::Vector3d a = pm.mesh.V.row(pm.mesh.F(f, 0)).transpose();
    Eigen::Vector3d b = pm.mesh.V.row(pm.mesh.F(f, 1)).transpose();
    Eigen::Vector3d c = pm.mesh.V.row(pm.mesh.F(f, 2)).transpose();
    Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    Eigen::Vector3d centroid = (a + b + c) / 3.0;
    const int part = pm.face_part[static_cast<std::size_t>(f)];
    ASSERT_GE(part, 0);
    ASSERT_LT(part, primitive_part_count(primitive.kind));
    const bool planar = primitive.kind == PrimitiveKind::Box || (primitive.kind == PrimitiveKind::Cylinder && part < 2);
    if (planar) {
      EXPECT_GT(n.dot(primitive_part_normal(primitive, part)), 1.0 - 1e-9) << "face " << f;
    } else if (primitive.kind == PrimitiveKind::Cylinder) {
      Eigen::Vector3d v = centroid - primitive.cylinder.center;
      Eigen::Vector3d across = v - v.dot(primitive.cylinder.axis) * primitive.cylinder.axis;
      EXPECT_GT(n.dot(across.normalized()), 0.85) << "face " << f;
    } else {
      EXPECT_GT(n.dot((centroid - primitive.sphere.center).normalized()), 0.9) << "face " << f;
    }
    EXPECT_EQ(nearest_primitive_part(primitive, centroid), part) << "face " << f;
  }
}

}  // namespace

TEST(PrimitiveMesh, box_is_closed_outward_with_its_volume) {
  Primitive p;
  p.kind = PrimitiveKind::Box;
  p.box = test::make_box({1, 2, 3}, {0.5, 1.0, 2.0}, test::rotation(37.0, {1, -1, 2}));
  PrimitiveMesh pm = box_mesh(p.box);
  EXPECT_EQ(pm.mesh.V.rows(), 8);
  EXPECT_EQ(pm.mesh.F.rows(), 12);
  VolumeCheck check = check_closed_volume(pm.mesh);
  EXPECT_TRUE(check.ok) << check.problem;
  EXPECT_NEAR(check.signed_volume, 8.0 * 0.5 * 1.0 * 2.0, 1e-9);
  expect_parts_outward(p, pm);
}

TEST(PrimitiveMesh, cylinder_is_closed_outward_with_its_volume) {
  for (int segments : {3, 8, 32, 100}) {
    Primitive p;
    p.kind = PrimitiveKind::Cylinder;
    p.cylinder = test::make_cylinder({-1, 0, 2}, {0.3, -1.0, 0.2}, 0.7, 1.5);
    PrimitiveMesh pm = cylinder_mesh(p.cylinder, segments);
    EXPECT_EQ(pm.mesh.V.rows(), 2 * segments + 2);
    EXPECT_EQ(pm.mesh.F.rows(), 4 * segments);
    VolumeCheck check = check_closed_volume(pm.mesh);
    EXPECT_TRUE(check.ok) << segments << ": " << check.problem;
    const double polygon_area = 0.5 * segments * 0.7 * 0.7 * std::sin(2.0 * kPi / segments);
    EXPECT_NEAR(check.signed_volume, polygon_area * 1.5, 1e-9) << segments;
    expect_parts_outward(p, pm);
  }
  EXPECT_THROW(cylinder_mesh(Cylinder{}, 2), std::invalid_argument);
}

TEST(PrimitiveMesh, icosphere_is_closed_outward_and_converges_to_the_sphere) {
  double previous_error = 1.0;
  for (int level = 0; level <= 4; ++level) {
    Primitive p;
    p.kind = PrimitiveKind::Sphere;
    p.sphere.center = Eigen::Vector3d(0.2, -0.3, 0.4);
    p.sphere.radius = 2.0;
    PrimitiveMesh pm = sphere_mesh(p.sphere, level);
    EXPECT_EQ(pm.mesh.F.rows(), 20 * (1 << (2 * level)));
    VolumeCheck check = check_closed_volume(pm.mesh);
    EXPECT_TRUE(check.ok) << level << ": " << check.problem;
    for (Eigen::Index v = 0; v < pm.mesh.V.rows(); ++v) {
      EXPECT_NEAR((pm.mesh.V.row(v).transpose() - p.sphere.center).norm(), 2.0, 1e-12);
    }
    const double error = 1.0 - check.signed_volume / (4.0 / 3.0 * kPi * 8.0);
    EXPECT_GT(error, 0.0);
    EXPECT_LT(error, previous_error);
    previous_error = error;
    expect_parts_outward(p, pm);
  }
  EXPECT_LT(previous_error, 0.01);
  EXPECT_THROW(sphere_mesh(Sphere{}, -1), std::invalid_argument);
  EXPECT_THROW(sphere_mesh(Sphere{}, 8), std::invalid_argument);
}

TEST(PrimitiveMesh, nearest_part_of_points_off_the_surface) {
  Primitive p;
  p.kind = PrimitiveKind::Cylinder;
  p.cylinder = test::make_cylinder({0, 0, 0}, {0, 0, 1}, 1.0, 2.0);
  EXPECT_EQ(nearest_primitive_part(p, {0.0, 0.0, 5.0}), 0);
  EXPECT_EQ(nearest_primitive_part(p, {0.1, 0.0, -0.95}), 1);
  EXPECT_EQ(nearest_primitive_part(p, {3.0, 0.0, 0.5}), 2);
  EXPECT_EQ(nearest_primitive_part(p, {0.5, 0.0, 0.1}), 2);
  EXPECT_THROW(primitive_part_normal(p, 2), std::invalid_argument);
}
