#include "cohandle/geometry/check_closed_volume.h"

#include <gtest/gtest.h>

#include "cohandle/geometry/primitive_mesh.h"

using namespace cohandle;

namespace {

Mesh unit_box() { return box_mesh(OrientedBox{}).mesh; }

Mesh without_face(const Mesh& m, Eigen::Index skip) {
  Mesh out = m;
  out.F.resize(m.F.rows() - 1, 3);
  for (Eigen::Index f = 0, k = 0; f < m.F.rows(); ++f) {
    if (f != skip) out.F.row(k++) = m.F.row(f);
  }
  return out;
}

}  // namespace

TEST(CheckClosedVolume, accepts_a_closed_outward_box) {
  VolumeCheck c = check_closed_volume(unit_box());
  EXPECT_TRUE(c.ok) << c.problem;
  EXPECT_NEAR(c.signed_volume, 8.0, 1e-12);
}

TEST(CheckClosedVolume, finds_holes_flips_duplicates_and_degenerate_faces) {
  Mesh open = without_face(unit_box(), 3);
  VolumeCheck c = check_closed_volume(open);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.boundary_edges, 3);

  Mesh inward = unit_box();
  inward.F.col(1).swap(inward.F.col(2));
  c = check_closed_volume(inward);
  EXPECT_FALSE(c.ok);
  EXPECT_LT(c.signed_volume, 0.0);
  EXPECT_NE(c.problem.find("signed volume"), std::string::npos);

  Mesh one_flipped = unit_box();
  std::swap(one_flipped.F(0, 1), one_flipped.F(0, 2));
  c = check_closed_volume(one_flipped);
  EXPECT_FALSE(c.ok);
  EXPECT_GT(c.non_manifold_edges, 0);

  Mesh duplicated = unit_box();
  duplicated.F.conservativeResize(13, 3);
  duplicated.F.row(12) = duplicated.F.row(0);
  c = check_closed_volume(duplicated);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.duplicate_faces, 1);

  Mesh degenerate = unit_box();
  degenerate.F.conservativeResize(13, 3);
  degenerate.F.row(12) << 0, 0, 1;
  c = check_closed_volume(degenerate);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.degenerate_faces, 1);

  Mesh extra_vertex = unit_box();
  extra_vertex.V.conservativeResize(9, 3);
  extra_vertex.V.row(8) << 5, 5, 5;
  c = check_closed_volume(extra_vertex);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.unreferenced_vertices, 1);
}
