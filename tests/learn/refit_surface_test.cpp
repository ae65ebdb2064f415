#include "cohandle/learn/refit_surface.h"

#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cohandle/error.h"

#include "learn_fixture.h"

using namespace cohandle;

namespace {

MatrixX3d noisy_cylinder(const Eigen::Vector3d& p, const Eigen::Vector3d& axis, double r, double length, double noise,
                         int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, noise);
  const Eigen::Vector3d a = axis.normalized();
  const Eigen::Vector3d b1 = a.unitOrthogonal(), b2 = a.cross(b1);
  MatrixX3d P(count, 3);
  for (int i = 0; i < count; ++i) {
    const double phi = 2 * learn_test::kPi * u(rng), t = (u(rng) - 0.5) * length, rr = r + n(rng);
    P.row(i) = (p + t * a + rr * (std::cos(phi) * b1 + std::sin(phi) * b2)).transpose();
  }
  return P;
}

}  // namespace

TEST(RefitSurface, cylinder_recovers_radius_axis_and_length_from_noisy_points) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 1.0, 0.1).normalized();
  const MatrixX3d P = noisy_cylinder({0.1, -0.2, 0.05}, axis, 0.12, 0.5, 0.002, 400, 3);
  const SurfaceFit fit = fit_cylinder(P, {});
  ASSERT_TRUE(fit.ok);
  ASSERT_EQ(fit.parameters.size(), 8u);
  EXPECT_NEAR(fit.parameters[6], 0.12, 0.002);
  EXPECT_GT(std::abs(Eigen::Vector3d(fit.parameters[3], fit.parameters[4], fit.parameters[5]).dot(axis)), 0.999);
  EXPECT_NEAR(fit.parameters[7], 0.5, 0.02);
  EXPECT_LT(fit.rms, 0.004);
}

TEST(RefitSurface, cylinder_converges_from_a_poor_start) {
  const MatrixX3d P = noisy_cylinder({0, 0, 0}, {0, 1, 0}, 0.08, 0.06, 0.0005, 300, 5);
  // A short wheel: the start is off in radius, axis and position.
  const SurfaceFit fit = fit_cylinder(P, {0.01, 0.0, -0.01, 0.15, 1.0, 0.0, 0.11, 0.06});
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.parameters[6], 0.08, 0.001);
  EXPECT_GT(std::abs(fit.parameters[4]), 0.999);
}

TEST(RefitSurface, plane_from_noisy_points_faces_outward) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::normal_distribution<double> n(0.0, 0.002);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  const Eigen::Vector3d b1 = normal.unitOrthogonal(), b2 = normal.cross(b1);
  MatrixX3d P(200, 3);
  for (int i = 0; i < 200; ++i) P.row(i) = (0.25 * normal + u(rng) * b1 + 0.3 * u(rng) * b2 + n(rng) * normal).transpose();
  const SurfaceFit fit = fit_plane(P, -normal);
  ASSERT_TRUE(fit.ok);
  const Eigen::Vector3d got(fit.parameters[0], fit.parameters[1], fit.parameters[2]);
  EXPECT_GT(got.dot(-normal), 0.9995);  // oriented along the given outward direction
  EXPECT_NEAR(fit.parameters[3], -0.25, 0.002);
}

TEST(RefitSurface, collinear_points_are_no_plane) {
  MatrixX3d P(5, 3);
  for (int i = 0; i < 5; ++i) P.row(i) << i * 0.1, 0, 0;
  EXPECT_FALSE(fit_plane(P, {0, 0, 1}).ok);
}

TEST(RefitSurface, sphere_by_algebraic_least_squares) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  MatrixX3d P(300, 3);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    P.row(i) = (Eigen::Vector3d(0.1, 0.2, -0.1) + (0.3 + 0.001 * n(rng)) * d).transpose();
  }
  const SurfaceFit fit = fit_sphere(P);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.parameters[0], 0.1, 0.002);
  EXPECT_NEAR(fit.parameters[3], 0.3, 0.002);
}

TEST(RefitSurface, free_form_is_quadratic_unless_cubic_pays) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  MatrixX3d Q(100, 3), C(100, 3);
  for (int i = 0; i < 100; ++i) {
    // A symmetric grid keeps the PCA frame of Q on the axes, so the quadratic is exact.
    const double gx = (i % 10) / 9.0 - 0.5, gy = 0.6 * ((i / 10) / 9.0 - 0.5);
    Q.row(i) << gx, gy, 0.3 * gx * gx - 0.2 * gx * gy;
    const double x = u(rng), y = 0.6 * u(rng);
    C.row(i) << x, y, 0.8 * x * x * x + 0.4 * y * y * x;
  }
  const SurfaceFit quadratic = fit_free_form(Q, {0, 0, 1}, 0.5);
  ASSERT_TRUE(quadratic.ok);
  EXPECT_EQ(quadratic.parameters[12], 2.0);
  EXPECT_LT(quadratic.rms, 1e-12);
  const SurfaceFit cubic = fit_free_form(C, {0, 0, 1}, 0.5);
  ASSERT_TRUE(cubic.ok);
  EXPECT_EQ(cubic.parameters[12], 3.0);
  EXPECT_EQ(cubic.parameters.size(), 13u + 10u);
  const SurfaceFit forced_quadratic = fit_free_form(C, {0, 0, 1}, 1e-9);
  EXPECT_EQ(forced_quadratic.parameters[12], 2.0);
  EXPECT_LT(cubic.rms, 0.5 * forced_quadratic.rms);
  // Projection moves each point along w onto the height field: by the vertical residual.
  EXPECT_NEAR((project_onto(cubic, C) - C).norm() / std::sqrt(100.0), cubic.rms, 1e-9);
}

TEST(RefitSurface, uses_the_original_points_not_the_abstraction) {
  // The abstraction's wheel is too big (r 0.1); the original mesh has r 0.07.
  std::mt19937 rng(1);
  const learn_test::Part abstracted = learn_test::make_wheel({0, 0, 0}, 0.1, 0.03);
  const learn_test::Part original = learn_test::make_wheel({0, 0, 0}, 0.07, 0.03, 48);
  Surface s = learn_test::make_surface(abstracted, 0, 0, "wheel", 0, rng);
  s.family = SurfaceFamily::Cylinder;
  s.parameters = {0, 0, 0, 0, 1, 0, 0.1, 0.06};
  s.support_faces = original.groups[0];
  bool ok = false;
  const Surface refit = refit_surface(s, original.mesh, SurfaceFamily::Cylinder, 0.5, &ok);
  ASSERT_TRUE(ok);
  EXPECT_NEAR(refit.parameters[6], 0.07, 0.002);  // the polygon's vertices are on r, its centroids inside
  EXPECT_EQ(refit.faces, s.faces);
  // Samples are re-projected onto the refit cylinder.
  const Eigen::Vector3d p(refit.parameters[0], refit.parameters[1], refit.parameters[2]);
  const Eigen::Vector3d a(refit.parameters[3], refit.parameters[4], refit.parameters[5]);
  for (Eigen::Index i = 0; i < refit.samples.rows(); ++i) {
    const Eigen::Vector3d q = refit.samples.row(i).transpose() - p;
    EXPECT_NEAR((q - q.dot(a) * a).norm(), refit.parameters[6], 1e-9);
  }
}

TEST(RefitSurface, too_few_points_leave_the_surface_unchanged) {
  Surface s;
  s.name = "flat:+z";
  s.family = SurfaceFamily::Plane;
  s.parameters = {0, 0, 1, 0};
  s.samples.resize(2, 3);
  s.samples << 0, 0, 0, 0, 0, 0;
  bool ok = true;
  const Surface out = refit_surface(s, Mesh{}, SurfaceFamily::Cylinder, 0.5, &ok);
  EXPECT_FALSE(ok);
  EXPECT_EQ(out.family, SurfaceFamily::Plane);
  EXPECT_EQ(out.parameters, s.parameters);
}

TEST(RefitSurface, support_face_out_of_range_is_an_input_error) {
  Mesh m;
  m.V = MatrixX3d::Zero(3, 3);
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  EXPECT_THROW(support_points(m, {0, 3}), InputError);
}
