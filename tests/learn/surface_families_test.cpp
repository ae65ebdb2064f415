#include "cohandle/learn/surface_families.h"

#include <random>

#include <gtest/gtest.h>

using namespace cohandle;

namespace {

MatrixX3d grid(double a, double b, double thickness, int n = 20) {
  MatrixX3d P(n * n, 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) P.row(i * n + j) << a * i / (n - 1.0), b * j / (n - 1.0), thickness * ((i + j) % 2);
  }
  return P;
}

}  // namespace

TEST(SurfaceFamilies, printed_planarity_needs_a_square_patch_relative_does_not) {
  const MatrixX3d square = grid(1, 1, 0), strip = grid(1, 0.25, 0);
  EXPECT_NEAR(family_scores(square, true).planar, 1.0, 1e-9);
  EXPECT_LT(family_scores(strip, true).planar, 0.2);  // YK14's formula as printed
  EXPECT_NEAR(family_scores(strip, false).planar, 1.0, 1e-9);
  EXPECT_NEAR(family_scores(strip, false).spherical, 0.0, 1e-9);
}

TEST(SurfaceFamilies, a_sphere_scores_spherical_and_not_planar) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  MatrixX3d P(2000, 3);
  for (int i = 0; i < P.rows(); ++i) P.row(i) = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized().transpose();
  EXPECT_GT(family_scores(P, false).spherical, 0.95);
  EXPECT_LT(family_scores(P, false).planar, 0.2);
  EXPECT_LT(family_scores(P, true).planar, 0.1);
}

TEST(SurfaceFamilies, degenerate_samples_score_zero) {
  MatrixX3d same = MatrixX3d::Zero(10, 3);
  EXPECT_EQ(family_scores(same, false).planar, 0.0);
  EXPECT_EQ(family_scores(same, false).spherical, 0.0);
  MatrixX3d line(4, 3);
  line << 0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0;
  EXPECT_EQ(family_scores(line, false).planar, 0.0);
  EXPECT_EQ(family_scores(MatrixX3d(0, 3), true).planar, 0.0);
}

TEST(SurfaceFamilies, cylinder_share_counts_radial_surfaces_only) {
  Surface radial, cap, box;
  radial.name = "wheel:radial";
  radial.primitive = "cylinder";
  cap.name = "wheel:+y";
  cap.primitive = "cylinder";
  box.name = "body:+y";
  box.primitive = "box";
  EXPECT_TRUE(is_cylinder_radial(radial));
  EXPECT_FALSE(is_cylinder_radial(cap));
  EXPECT_FALSE(is_cylinder_radial(box));
  const ClusterFamily f = cluster_family({&radial, &radial, &cap}, 0.9, false);
  EXPECT_NEAR(f.p_cylinder, 2.0 / 3.0, 1e-12);
  EXPECT_EQ(f.family, SurfaceFamily::FreeForm);  // 2/3 is below the threshold
  EXPECT_EQ(cluster_family({&radial, &radial}, 0.9, false).family, SurfaceFamily::Cylinder);
  EXPECT_EQ(cluster_family({}, 0.9, false).family, SurfaceFamily::FreeForm);
}
