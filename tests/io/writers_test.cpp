#include <vector>

#include <gtest/gtest.h>

#include "cohandle/io/mesh_io.h"
#include "io/io_test_support.h"

using namespace cohandle;
using cohandle_io_test::expect_input_error;
using cohandle_io_test::TempDir;

namespace {

// Two labelled parts whose labels interleave, with coordinates that need full double precision.
Mesh labelled_mesh() {
  Mesh m;
  m.V.resize(5, 3);
  m.V << 0.1, 0.2, 0.3, 1.0 / 3.0, 0, 0, 0, 1, 0, 1, 1, 1e-7, -2.5, 0.75, 3.25;
  m.F.resize(4, 3);
  m.F << 0, 1, 2, 1, 3, 2, 0, 2, 4, 2, 3, 4;
  m.labels = {"body", "wheel left", "body", "door"};
  return m;
}

}  // namespace

TEST(MeshWriters, obj_and_ply_round_trip_exactly) {
  TempDir dir;
  const Mesh m = labelled_mesh();
  for (const std::string name : {"r.obj", "r.ply"}) {
    const std::string path = dir.file(name);
    write_mesh(path, m);
    const Mesh back = read_mesh(path);
    EXPECT_EQ(back.V, m.V) << name;
    EXPECT_EQ(back.F, m.F) << name;
    EXPECT_EQ(back.labels, m.labels) << name;
  }
}

TEST(MeshWriters, glb_round_trips_within_float_precision) {
  TempDir dir;
  Mesh m = labelled_mesh();
  m.labels = {"body", "body", "wheel left", "door"};  // parts contiguous, so face order is kept
  const std::string path = dir.file("r.glb");
  write_mesh(path, m);
  const Mesh back = read_mesh(path);
  ASSERT_EQ(back.V.rows(), m.V.rows());
  const Eigen::MatrixXd as_float = m.V.cast<float>().cast<double>();
  EXPECT_EQ(Eigen::MatrixXd(back.V), as_float);
  EXPECT_LT((back.V - m.V).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(back.F, m.F);
  EXPECT_EQ(back.labels, m.labels);
}

TEST(MeshWriters, glb_groups_interleaved_labels_into_one_node_each) {
  TempDir dir;
  const Mesh m = labelled_mesh();
  const std::string path = dir.file("i.glb");
  write_glb(path, m);
  const Mesh back = read_mesh(path);
  ASSERT_EQ(back.F.rows(), 4);
  EXPECT_EQ(back.labels, (std::vector<std::string>{"body", "body", "wheel left", "door"}));
  EXPECT_EQ(back.F.row(0), m.F.row(0));
  EXPECT_EQ(back.F.row(1), m.F.row(2));
  EXPECT_EQ(back.F.row(2), m.F.row(1));
  EXPECT_EQ(back.F.row(3), m.F.row(3));
}

TEST(MeshWriters, unlabelled_meshes_stay_unlabelled) {
  TempDir dir;
  Mesh m = labelled_mesh();
  m.labels.clear();
  for (const std::string name : {"u.obj", "u.ply", "u.glb"}) {
    const std::string path = dir.file(name);
    write_mesh(path, m);
    const Mesh back = read_mesh(path);
    EXPECT_TRUE(back.labels.empty()) << name;
    EXPECT_EQ(back.F.rows(), m.F.rows()) << name;
  }
}

TEST(MeshWriters, unwritable_path_is_an_input_error) {
  TempDir dir;
  const Mesh m = labelled_mesh();
  for (const std::string name : {"r.obj", "r.ply", "r.glb"}) {
    const std::string path = dir.file("no-such-folder/" + name);
    expect_input_error([&] { write_mesh(path, m); }, path, 0);
  }
  const std::string stl = dir.file("r.stl");
  const std::string message = expect_input_error([&] { write_mesh(stl, m); }, stl, 0);
  EXPECT_NE(message.find(".obj, .ply, .glb"), std::string::npos) << message;
}
