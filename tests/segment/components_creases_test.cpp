#include <set>

#include <gtest/gtest.h>

#include "cohandle/io/mesh_io.h"
#include "cohandle/segment/components_creases.h"
#include "segment_fixtures.h"
#include "support/test_support.h"

using namespace cohandle;
using cohandle::test::MeshBuilder;

namespace {

int distinct(const std::vector<int>& ids) { return static_cast<int>(std::set<int>(ids.begin(), ids.end()).size()); }

}  // namespace

TEST(ComponentsCreases, separates_two_disjoint_boxes) {
  MeshBuilder b;
  b.box({0, 0, 0}, {1, 1, 1});
  b.box({3, 0, 0}, {4, 2, 1});
  const Mesh mesh = b.mesh();
  const ComponentsCreasesResult r = segment_components_creases(mesh, {});
  EXPECT_EQ(r.component_count, 2);
  ASSERT_EQ(r.segment_count, 2);
  for (int f = 0; f < 12; ++f) EXPECT_EQ(r.face_segment[f], 0);
  for (int f = 12; f < 24; ++f) EXPECT_EQ(r.face_segment[f], 1);
}

TEST(ComponentsCreases, keeps_a_box_whole_because_its_edges_are_convex) {
  MeshBuilder b;
  b.box({0, 0, 0}, {1, 1, 1});
  const ComponentsCreasesResult r = segment_components_creases(b.mesh(), {});
  EXPECT_EQ(r.segment_count, 1);
  EXPECT_EQ(r.crease_edge_count, 0);
}

TEST(ComponentsCreases, cuts_fused_blocks_along_the_concave_junction) {
  const Mesh mesh = test::fused_blocks();
  const ComponentsCreasesResult r = segment_components_creases(mesh, {});
  EXPECT_EQ(r.component_count, 1);
  ASSERT_EQ(r.segment_count, 2);
  // The upper block's faces are the ones with a vertex above y = 1.
  for (int f = 0; f < mesh.F.rows(); ++f) {
    bool upper = false;
    for (int k = 0; k < 3; ++k) upper = upper || mesh.V(mesh.F(f, k), 1) > 1.5;
    EXPECT_EQ(r.face_segment[f] == r.face_segment[mesh.F.rows() - 1], upper) << "face " << f;
  }
  ComponentsCreasesOptions none;
  none.crease_edges = "none";
  EXPECT_EQ(segment_components_creases(mesh, none).segment_count, 1);
  ComponentsCreasesOptions blunt;
  blunt.crease_angle_deg = 95;  // the junction is at 90°
  EXPECT_EQ(segment_components_creases(mesh, blunt).segment_count, 1);
}

TEST(ComponentsCreases, keeps_a_coarse_or_fine_cylinder_whole_by_default) {
  for (int around : {6, 24}) {
    MeshBuilder b;
    b.cylinder({0, 0, 0}, 0.5, 0.3, around);
    EXPECT_EQ(segment_components_creases(b.mesh(), {}).segment_count, 1) << around << " sides";
  }
}

TEST(ComponentsCreases, all_creases_split_a_box_into_faces_and_a_cylinder_into_tread_and_caps) {
  ComponentsCreasesOptions all;
  all.crease_edges = "all";
  MeshBuilder box;
  box.box({0, 0, 0}, {1, 1, 1});
  EXPECT_EQ(segment_components_creases(box.mesh(), all).segment_count, 6);
  MeshBuilder cylinder;
  cylinder.cylinder({0, 0, 0}, 0.5, 0.5, 24);
  const Mesh mesh = cylinder.mesh();
  const ComponentsCreasesResult r = segment_components_creases(mesh, all);
  ASSERT_EQ(r.segment_count, 3);
  // Tread quads first, then the two cap triangles, for each of the 24 sides.
  for (int j = 0; j < 24; ++j) {
    EXPECT_EQ(r.face_segment[4 * j], r.face_segment[0]);
    EXPECT_EQ(r.face_segment[4 * j + 2], r.face_segment[2]);
    EXPECT_EQ(r.face_segment[4 * j + 3], r.face_segment[3]);
  }
  EXPECT_EQ(distinct({r.face_segment[0], r.face_segment[2], r.face_segment[3]}), 3);
}

TEST(ComponentsCreases, merges_a_small_separate_bit_into_the_nearest_part) {
  MeshBuilder b;
  b.box({0, 0, 0}, {1, 1, 1});
  b.box({5, 0, 0}, {6, 1, 1});
  b.box({1.01, 0.4, 0.4}, {1.05, 0.44, 0.44});  // a tiny knob next to the first box
  const Mesh mesh = b.mesh();
  const ComponentsCreasesResult r = segment_components_creases(mesh, {});
  EXPECT_EQ(r.component_count, 3);
  EXPECT_EQ(r.merged_count, 1);
  ASSERT_EQ(r.segment_count, 2);
  for (int f = 24; f < 36; ++f) EXPECT_EQ(r.face_segment[f], r.face_segment[0]);
  ComponentsCreasesOptions keep;
  keep.min_segment_area = 0.0;
  EXPECT_EQ(segment_components_creases(mesh, keep).segment_count, 3);
}

TEST(ComponentsCreases, welds_split_vertices_of_obj_style_meshes) {
  // Every triangle has its own vertices, as OBJ files with per-face normals often do, and the
  // copies differ by rounding noise far below the weld tolerance.
  MeshBuilder b(/*split=*/true);
  b.box({0, 0, 0}, {1, 1, 1});
  Mesh mesh = b.mesh();
  ASSERT_EQ(mesh.V.rows(), 36);
  for (int i = 0; i < mesh.V.rows(); ++i) mesh.V(i, 0) += 1e-9 * (i % 3);
  EXPECT_EQ(segment_components_creases(mesh, {}).segment_count, 1);
  ComponentsCreasesOptions exact;
  exact.weld_tolerance = 0.0;
  exact.min_segment_area = 0.0;
  const ComponentsCreasesResult r = segment_components_creases(mesh, exact);
  EXPECT_GT(r.component_count, 1);
}

TEST(ComponentsCreases, rejects_invalid_options) {
  ComponentsCreasesOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why));
  o.crease_angle_deg = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("crease_angle_deg"), std::string::npos);
  o = {};
  o.crease_edges = "convex";
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("convex"), std::string::npos);
  o = {};
  o.min_segment_area = 1.0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_THROW(segment_components_creases(test::fused_blocks(), o), std::invalid_argument);
}

TEST(ComponentsCreases, a_split_vertex_obj_file_is_one_part) {
  // A cube written the way exporters with per-face normals write it: four vertices of its own
  // for every side.
  test::TempDir dir;
  std::string obj;
  const int sides[6][4][3] = {{{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}, {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
                              {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}, {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}},
                              {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}}, {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}};
  for (int s = 0; s < 6; ++s) {
    for (int k = 0; k < 4; ++k) {
      obj += "v " + std::to_string(sides[s][k][0]) + " " + std::to_string(sides[s][k][1]) + " " +
             std::to_string(sides[s][k][2]) + "\n";
    }
  }
  for (int s = 0; s < 6; ++s) {
    obj += "f " + std::to_string(4 * s + 1) + " " + std::to_string(4 * s + 2) + " " + std::to_string(4 * s + 3) + " " +
           std::to_string(4 * s + 4) + "\n";
  }
  test::write_file(dir / "cube.obj", obj);
  const Mesh mesh = read_mesh(dir / "cube.obj");
  ASSERT_EQ(mesh.V.rows(), 24);
  const ComponentsCreasesResult r = segment_components_creases(mesh, {});
  EXPECT_EQ(r.component_count, 1);
  EXPECT_EQ(r.segment_count, 1);
}
