#include <cmath>
#include <map>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cohandle/io/mesh_io.h"
#include "io/io_test_support.h"

using namespace cohandle;
using cohandle_io_test::TempDir;

namespace {

// Twice the signed area of triangle f seen along +z.
double signed_area_z(const Mesh& m, Eigen::Index f) {
  const Eigen::RowVector3d a = m.V.row(m.F(f, 0));
  const Eigen::RowVector3d b = m.V.row(m.F(f, 1));
  const Eigen::RowVector3d c = m.V.row(m.F(f, 2));
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

}  // namespace

TEST(ObjReader, reads_positions_and_triangles_exactly) {
  TempDir dir;
  const std::string path = dir.write("t.obj", "v 0.1 0.2 0.3\nv 1 0 0\nv 0 1 0.000000000000001\nf 1 2 3\n");
  const Mesh m = read_mesh(path);
  ASSERT_EQ(m.V.rows(), 3);
  ASSERT_EQ(m.F.rows(), 1);
  EXPECT_EQ(m.V(0, 0), 0.1);
  EXPECT_EQ(m.V(0, 2), 0.3);
  EXPECT_EQ(m.V(2, 2), 1e-15);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_TRUE(m.labels.empty());
}

TEST(ObjReader, groups_and_objects_become_labels) {
  TempDir dir;
  const std::string path = dir.write("g.obj",
                                     "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                     "g body\nf 1 2 3\nf 2 4 3\n"
                                     "o wheel\nf 1 2 4\n"
                                     "g door\nusemtl red\nf 1 3 4\n");
  const Mesh m = read_mesh(path);
  ASSERT_EQ(m.F.rows(), 4);
  EXPECT_EQ(m.labels, (std::vector<std::string>{"body", "body", "wheel", "door"}));
}

TEST(ObjReader, ungrouped_faces_get_default_when_others_are_grouped) {
  TempDir dir;
  const std::string path = dir.write("d.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\ng part\nf 3 2 1\n");
  const Mesh m = read_mesh(path);
  EXPECT_EQ(m.labels, (std::vector<std::string>{"default", "part"}));
}

TEST(ObjReader, quad_and_convex_polygon_become_fans_with_their_label) {
  TempDir dir;
  const std::string path = dir.write("q.obj",
                                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -0.5 0.5 0\n"
                                     "g quad\nf 1 2 3 4\ng penta\nf 1 2 3 4 5\n");
  const Mesh m = read_mesh(path);
  ASSERT_EQ(m.F.rows(), 5);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(m.labels, (std::vector<std::string>{"quad", "quad", "penta", "penta", "penta"}));
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) EXPECT_GT(signed_area_z(m, f), 0);
}

TEST(ObjReader, non_convex_polygon_is_ear_clipped_inside_its_outline) {
  // An L-shaped hexagon in the plane x = 2 (so the best-fit plane is not the xy plane); a fan
  // from the first corner (the one next to the reflex corner) would flip a triangle.
  TempDir dir;
  const std::string path = dir.write("l.obj",
                                     "v 2 2 1\nv 2 1 1\nv 2 1 2\nv 2 0 2\nv 2 0 0\nv 2 2 0\n"
                                     "f 1 2 3 4 5 6\n");
  const Mesh m = read_mesh(path);
  ASSERT_EQ(m.F.rows(), 4);
  double area = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::RowVector3d a = m.V.row(m.F(f, 0));
    const Eigen::RowVector3d n = (m.V.row(m.F(f, 1)) - a).cross(m.V.row(m.F(f, 2)) - a);
    EXPECT_GT(n.x(), 0) << "triangle " << f << " flipped or outside the outline";
    area += 0.5 * n.norm();
    // Centroids inside the L: not in the missing square y > 1, z > 1.
    const Eigen::RowVector3d c = (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))) / 3.0;
    EXPECT_FALSE(c.y() > 1 && c.z() > 1) << "triangle " << f;
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
}

TEST(ObjReader, negative_indices_count_back_from_the_latest_vertex) {
  TempDir dir;
  const std::string path = dir.write("n.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nf -4 -1 -2\n");
  const Mesh m = read_mesh(path);
  ASSERT_EQ(m.F.rows(), 2);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 3, 2));
}

TEST(ObjReader, tolerates_colours_texcoords_normals_and_missing_materials) {
  TempDir dir;
  const std::string path = dir.write("c.obj",
                                     "mtllib nowhere.mtl\n"
                                     "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\n"
                                     "vt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
                                     "usemtl missing\ns 1\n"
                                     "f 1/1/1 2/2/1 3/3/1\nf 1//1 3//1 2//1\n");
  const Mesh m = read_mesh(path);
  ASSERT_EQ(m.V.rows(), 3);
  ASSERT_EQ(m.F.rows(), 2);
  EXPECT_EQ(m.V(1, 0), 1.0);
  EXPECT_EQ(m.V(1, 1), 0.0);  // the colour must not leak into the position
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 1));
}

TEST(ObjReader, handles_crlf_line_ends_and_comments) {
  TempDir dir;
  const std::string path = dir.write("w.obj", "# comment\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\ng a\r\nf 1 2 3\r\n");
  const Mesh m = read_mesh(path);
  ASSERT_EQ(m.F.rows(), 1);
  EXPECT_EQ(m.labels, (std::vector<std::string>{"a"}));
}
