#include "cohandle/learn/dof_statistics.h"

#include <cmath>

#include <gtest/gtest.h>

using namespace cohandle;

TEST(DofStatistics, axial_angles_fold_into_half_open_interval) {
  EXPECT_DOUBLE_EQ(fold_axial_angle(90.0), 90.0);
  EXPECT_DOUBLE_EQ(fold_axial_angle(-90.0), 90.0);
  EXPECT_DOUBLE_EQ(fold_axial_angle(100.0), -80.0);
  EXPECT_DOUBLE_EQ(fold_axial_angle(-135.0), 45.0);
  EXPECT_DOUBLE_EQ(fold_axial_angle(360.0 + 30.0), 30.0);
}

TEST(DofStatistics, rotation_statistics_do_not_see_the_seam) {
  LearnOptions o;
  std::vector<double> values{89.0, -89.0, 88.0, -88.0};
  const DofStatistics d = dof_statistics(Dof::Rx, values, o.rotation_std_deg, o);
  EXPECT_LT(d.std, 2.0);  // 88..92 after unwrapping, not -89..89
  EXPECT_NEAR(std::abs(d.mean), 90.0, 1e-9);
  EXPECT_EQ(d.state, DofState::Fixed);
  EXPECT_LE(d.max - d.min, 4.0 + 1e-9);
}

TEST(DofStatistics, state_follows_threshold_and_mode) {
  LearnOptions o;
  std::vector<double> spread{0.0, 0.2, 0.4};
  DofStatistics d = dof_statistics(Dof::Tx, spread, o.translation_std, o);
  EXPECT_EQ(d.state, DofState::Free);
  EXPECT_NEAR(d.std, 0.2, 1e-12);
  EXPECT_NEAR(d.range_min, 0.2 - 3 * 0.2, 1e-12);
  EXPECT_NEAR(d.range_max, 0.2 + 3 * 0.2, 1e-12);
  EXPECT_EQ(d.count, 3);
  std::vector<double> tight{0.1, 0.1001, 0.0999};
  EXPECT_EQ(dof_statistics(Dof::Tx, tight, o.translation_std, o).state, DofState::Fixed);
  o.dof_mode = "ranged";
  EXPECT_EQ(dof_statistics(Dof::Tx, tight, o.translation_std, o).state, DofState::Ranged);
  o.dof_mode = "unconstrained";
  EXPECT_EQ(dof_statistics(Dof::Tx, tight, o.translation_std, o).state, DofState::Free);
}

TEST(DofStatistics, single_value_and_zero_threshold_are_fixed_and_finite) {
  LearnOptions o;
  std::vector<double> one{0.3};
  const DofStatistics d = dof_statistics(Dof::Sx, one, 0.0, o);
  EXPECT_EQ(d.std, 0.0);
  EXPECT_EQ(d.state, DofState::Fixed);
  EXPECT_EQ(d.range_min, 0.3);
  std::vector<double> same{0.0, 0.0};
  EXPECT_EQ(dof_statistics(Dof::Sz, same, 0.0, o).state, DofState::Fixed);
}

TEST(DofStatistics, surface_values_skip_undefined_rotations) {
  Surface strip;
  strip.samples.resize(4, 3);
  strip.samples << 0, 0, 0, 1, 0, 0, 0, 0.1, 0, 1, 0.1, 0;  // e1 along x
  auto v = surface_dof_values(strip);
  EXPECT_NEAR(v.at(Dof::Tx), 0.5, 1e-12);
  EXPECT_NEAR(v.at(Dof::Sx), 1.0, 1e-12);
  EXPECT_NEAR(v.at(Dof::Sz), 0.0, 1e-12);
  EXPECT_EQ(v.count(Dof::Rx), 0u);  // e1 along x has no yz projection
  EXPECT_NEAR(v.at(Dof::Rz), 0.0, 1e-9);
  EXPECT_NEAR(std::abs(v.at(Dof::Ry)), 90.0, 1e-9);
  EXPECT_EQ(v.count(Dof::R), 0u);
  Surface square;
  square.samples.resize(4, 3);
  square.samples << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0;  // e1 undefined
  v = surface_dof_values(square);
  EXPECT_EQ(v.count(Dof::Rx) + v.count(Dof::Ry) + v.count(Dof::Rz), 0u);
  Surface cylinder;
  cylinder.family = SurfaceFamily::Cylinder;
  cylinder.parameters = {0, 0, 0, 0, 1, 0, 0.2, 0.05};
  v = surface_dof_values(cylinder);
  EXPECT_EQ(v.at(Dof::R), 0.2);
  EXPECT_EQ(v.at(Dof::L), 0.05);
  EXPECT_EQ(v.count(Dof::Sx), 0u);  // no samples, no spans
}

TEST(DofStatistics, rotation_axis_comes_from_the_faces_when_given) {
  // A unit square of two triangles whose (few, unlucky) samples happen to lie along x.
  Mesh volume;
  volume.V.resize(4, 3);
  volume.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  volume.F.resize(2, 3);
  volume.F << 0, 1, 2, 0, 2, 3;
  Surface s;
  s.faces = {0, 1};
  s.samples.resize(3, 3);
  s.samples << 0.1, 0.5, 0, 0.5, 0.52, 0, 0.9, 0.5, 0;
  EXPECT_EQ(surface_dof_values(s).count(Dof::Rz), 1u);         // the samples say e1 = x
  EXPECT_EQ(surface_dof_values(s, &volume).count(Dof::Rz), 0u);  // the square has no e1
  EXPECT_NEAR(in_plane_isotropy(s, &volume), 1.0, 1e-12);
  EXPECT_LT(in_plane_isotropy(s), 0.1);
}
