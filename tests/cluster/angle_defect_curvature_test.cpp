// Angle-defect curvature (HS19 Eq. 3.1-3.2), the curvature histogram features and the 15-D
// HS19 surface feature.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "cohandle/cluster/angle_defect_curvature.h"
#include "cohandle/cluster/curvature_histogram.h"
#include "cohandle/cluster/hs19_surface_feature.h"

namespace cohandle {
namespace {

std::vector<int> all_faces(const Mesh& m) {
  std::vector<int> f(static_cast<std::size_t>(m.F.rows()));
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = static_cast<int>(i);
  return f;
}

// The unit cube, 8 shared vertices, 12 outward triangles.
Mesh cube() {
  Mesh m;
  m.V.resize(8, 3);
  for (int v = 0; v < 8; ++v) m.V.row(v) << (v & 1), (v >> 1) & 1, (v >> 2) & 1;
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3,  // z = 0
      4, 5, 6, 5, 7, 6,     // z = 1
      0, 1, 4, 1, 5, 4,     // y = 0
      2, 6, 3, 3, 6, 7,     // y = 1
      0, 4, 2, 2, 4, 6,     // x = 0
      1, 3, 5, 3, 7, 5;     // x = 1
  return m;
}

// A UV sphere of radius r: two poles and `rings` rings of `sides` vertices.
Mesh uv_sphere(double r, int rings, int sides) {
  Mesh m;
  m.V.resize(rings * sides + 2, 3);
  for (int i = 0; i < rings; ++i) {
    const double phi = M_PI * (i + 1) / (rings + 1);
    for (int j = 0; j < sides; ++j) {
      const double t = 2 * M_PI * j / sides;
      m.V.row(i * sides + j) << r * std::sin(phi) * std::cos(t), r * std::sin(phi) * std::sin(t), r * std::cos(phi);
    }
  }
  const int north = rings * sides, south = north + 1;
  m.V.row(north) << 0, 0, r;
  m.V.row(south) << 0, 0, -r;
  std::vector<Eigen::Vector3i> F;
  for (int j = 0; j < sides; ++j) {
    const int k = (j + 1) % sides;
    F.emplace_back(north, j, k);
    F.emplace_back(south, (rings - 1) * sides + k, (rings - 1) * sides + j);
    for (int i = 0; i + 1 < rings; ++i) {
      F.emplace_back(i * sides + j, (i + 1) * sides + j, (i + 1) * sides + k);
      F.emplace_back(i * sides + j, (i + 1) * sides + k, i * sides + k);
    }
  }
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i].transpose();
  return m;
}

// A regular hexagon fan around a centre vertex 0 in the plane z = 0.
Mesh flat_fan() {
  Mesh m;
  m.V.resize(7, 3);
  m.V.row(0) << 0, 0, 0;
  for (int j = 0; j < 6; ++j) m.V.row(j + 1) << std::cos(M_PI * j / 3), std::sin(M_PI * j / 3), 0;
  m.F.resize(6, 3);
  for (int j = 0; j < 6; ++j) m.F.row(j) << 0, j + 1, (j + 1) % 6 + 1;
  return m;
}

TEST(AngleDefectCurvature, cube_corner_is_a_quarter_turn) {
  const Mesh m = cube();
  const AngleDefectCurvature K = angle_defect_curvature(m.V, m.F, all_faces(m));
  ASSERT_EQ(K.vertices.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_FALSE(K.boundary[i]);
    EXPECT_NEAR(K.defect[static_cast<Eigen::Index>(i)], M_PI / 2, 1e-12);
  }
  EXPECT_NEAR(K.defect.sum(), 4 * M_PI, 1e-12);
  EXPECT_NEAR(K.area.sum(), 6.0, 1e-12);  // the area shares partition the surface
}

TEST(AngleDefectCurvature, flat_interior_vertex_has_none) {
  const Mesh m = flat_fan();
  const AngleDefectCurvature K = angle_defect_curvature(m.V, m.F, all_faces(m));
  ASSERT_EQ(K.vertices[0], 0);
  EXPECT_FALSE(K.boundary[0]);
  EXPECT_EQ(K.defect[0], 0.0);
  EXPECT_EQ(K.curvature[0], 0.0);
  // Rim vertices are boundary vertices: π minus their two 60° angles.
  for (std::size_t i = 1; i < 7; ++i) {
    EXPECT_TRUE(K.boundary[i]);
    EXPECT_NEAR(K.defect[static_cast<Eigen::Index>(i)], M_PI / 3, 1e-12);
  }
}

TEST(AngleDefectCurvature, sphere_totals_four_pi) {
  for (double r : {0.1, 1.0, 3.0}) {
    const Mesh m = uv_sphere(r, 9, 16);
    const AngleDefectCurvature K = angle_defect_curvature(m.V, m.F, all_faces(m));
    EXPECT_NEAR(K.defect.sum(), 4 * M_PI, 1e-9);
    for (char b : K.boundary) EXPECT_FALSE(b);
    // Σ K dA = Σ defect, and K ≈ 1 / r^2 on a fine sphere.
    EXPECT_NEAR((K.curvature.array() * K.area.array()).sum(), 4 * M_PI, 1e-9);
    EXPECT_NEAR(K.curvature[4 * 16 + 3], 1.0 / (r * r), 0.2 / (r * r));
  }
}

TEST(AngleDefectCurvature, a_patch_of_a_mesh_has_its_own_boundary) {
  const Mesh m = cube();
  const AngleDefectCurvature K = angle_defect_curvature(m.V, m.F, {0, 1});  // the face z = 0
  ASSERT_EQ(K.vertices.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(K.boundary[i]);
    EXPECT_NEAR(K.defect[static_cast<Eigen::Index>(i)], M_PI / 2, 1e-12);
  }
  EXPECT_THROW(angle_defect_curvature(m.V, m.F, {12}), std::invalid_argument);
}

TEST(NormalizeCurvature, maps_onto_minus_one_to_one) {
  const Eigen::VectorXd k = (Eigen::VectorXd(4) << 3.0, 1.0, 2.0, 5.0).finished();
  const Eigen::VectorXd n = normalize_curvature(k);
  EXPECT_DOUBLE_EQ(n[0], 0.0);
  EXPECT_DOUBLE_EQ(n[1], -1.0);
  EXPECT_DOUBLE_EQ(n[2], -0.5);
  EXPECT_DOUBLE_EQ(n[3], 1.0);
  EXPECT_EQ(normalize_curvature(Eigen::VectorXd::Constant(5, 2.5)), Eigen::VectorXd::Zero(5));
  EXPECT_EQ(normalize_curvature(Eigen::VectorXd()).size(), 0);
}

TEST(CurvatureHistogram, means_of_the_three_most_frequent_bins) {
  const Eigen::VectorXd v = (Eigen::VectorXd(8) << -1.0, -0.95, 0.05, 0.1, 0.15, 0.99, 1.0, 0.5).finished();
  const CurvatureHistogram h = curvature_histogram(v, 10, 3);
  EXPECT_EQ(h.counts, (std::vector<int>{2, 0, 0, 0, 0, 3, 0, 1, 0, 2}));
  EXPECT_EQ(h.top_bins, (std::vector<int>{5, 0, 9}));  // ties by lower bin
  EXPECT_NEAR(h.top_means[0], 0.1, 1e-12);
  EXPECT_NEAR(h.top_means[1], -0.975, 1e-12);
  EXPECT_NEAR(h.top_means[2], 0.995, 1e-12);
}

TEST(CurvatureHistogram, empty_bins_give_zero_not_nan) {
  const CurvatureHistogram h = curvature_histogram(Eigen::VectorXd::Constant(4, -0.5), 10, 3);
  EXPECT_EQ(h.top_bins[0], 2);
  EXPECT_DOUBLE_EQ(h.top_means[0], -0.5);
  EXPECT_EQ(h.top_means[1], 0.0);
  EXPECT_EQ(h.top_means[2], 0.0);
  EXPECT_TRUE(curvature_histogram(Eigen::VectorXd(), 10, 3).top_means.isZero());
  EXPECT_THROW(curvature_histogram(Eigen::VectorXd(), 2, 3), std::invalid_argument);
}

TEST(Hs19SurfaceFeature, of_a_cube_face) {
  Mesh m = cube();
  Surface top;
  top.name = "box:+z";
  top.faces = {2, 3};
  top.normal = Eigen::Vector3d::UnitZ();
  const Eigen::VectorXd x = hs19_surface_feature(m, top);
  ASSERT_EQ(x.size(), 15);
  // A square: e1, e2 span the face from the world axes, e3 is the face normal.
  EXPECT_TRUE(x.segment<3>(0).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(x.segment<3>(3).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(x.segment<3>(6).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(x.segment<3>(9).isApprox(Eigen::Vector3d::UnitZ()));
  // Corners with one triangle have twice the curvature of those with two: -1 and 1 after Eq.
  // 3.2, two vertices each, and no third occupied bin.
  EXPECT_DOUBLE_EQ(x[12], -1.0);
  EXPECT_DOUBLE_EQ(x[13], 1.0);
  EXPECT_DOUBLE_EQ(x[14], 0.0);

  // Stretched along x the face is no longer square, and its features stay the same.
  m.V.col(0) *= 3.0;
  const Eigen::VectorXd y = hs19_surface_feature(m, top);
  EXPECT_TRUE(y.isApprox(x));
  Surface none;
  EXPECT_THROW(hs19_surface_feature(m, none), std::invalid_argument);
}

}  // namespace
}  // namespace cohandle
