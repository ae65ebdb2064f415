#include <cmath>
#include <cstdint>
#include <utility>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include "cohandle/io/mesh_io.h"
#include "io/binary_bytes.h"
#include "io/io_test_support.h"

using namespace cohandle;
using cohandle_io_test::BinaryBytes;
using cohandle_io_test::TempDir;

namespace {

const char* kPlyHeaderAscii =
    "ply\nformat ascii 1.0\ncomment a unit square as one quad\n"
    "element vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
    "element face 1\nproperty list uchar int vertex_indices\n"
    "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";

void expect_unit_square(const Mesh& m) {
  ASSERT_EQ(m.V.rows(), 4);
  ASSERT_EQ(m.F.rows(), 2);
  EXPECT_EQ(m.V.row(2), Eigen::RowVector3d(1, 1, 0));
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
}

std::string binary_ply(bool big_endian) {
  BinaryBytes b(big_endian);
  b.text(std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
         " 1.0\nelement vertex 4\nproperty double x\nproperty float nx\nproperty double y\nproperty double z\n"
         "element face 1\nproperty list uchar uint vertex_indices\nproperty short label\n"
         "comment label 7 lid\nend_header\n");
  const double xy[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (const auto& p : xy) b.put<double>(p[0]).put<float>(0.5f).put<double>(p[1]).put<double>(0.0);
  b.put<std::uint8_t>(4).put<std::uint32_t>(0).put<std::uint32_t>(1).put<std::uint32_t>(2).put<std::uint32_t>(3);
  b.put<std::int16_t>(7);
  return b.str();
}

std::string binary_stl_two_triangles() {
  BinaryBytes b;
  b.text(std::string(80, ' ')).put<std::uint32_t>(2);
  const float tris[2][9] = {{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0}};
  for (const auto& t : tris) {
    b.put<float>(0).put<float>(0).put<float>(1);
    for (float c : t) b.put<float>(c);
    b.put<std::uint16_t>(0);
  }
  return b.str();
}

}  // namespace

TEST(MeshFormat, from_extension_case_insensitive) {
  EXPECT_EQ(mesh_format_from_path("a/b.OBJ"), MeshFormat::Obj);
  EXPECT_EQ(mesh_format_from_path("x.off"), MeshFormat::Off);
  EXPECT_EQ(mesh_format_from_path("x.Ply"), MeshFormat::Ply);
  EXPECT_EQ(mesh_format_from_path("x.stl"), MeshFormat::Stl);
  EXPECT_EQ(mesh_format_from_path("x.gltf"), MeshFormat::Gltf);
  EXPECT_EQ(mesh_format_from_path("x.glb"), MeshFormat::Glb);
  EXPECT_EQ(mesh_format_from_path("x.txt"), std::nullopt);
  EXPECT_EQ(mesh_format_from_path("dir.obj/file"), std::nullopt);
}

TEST(OffReader, reads_polygons_and_triangulates) {
  TempDir dir;
  const std::string path = dir.write("s.off", "OFF\n# square\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const Mesh m = read_mesh(path);
  expect_unit_square(m);
  EXPECT_TRUE(m.labels.empty());
}

TEST(OffReader, accepts_counts_on_the_keyword_line_and_colours) {
  TempDir dir;
  const std::string path =
      dir.write("c.off", "COFF 4 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n1 1 0 0 0 255 255\n0 1 0 1 1 1 255\n"
                         "4 0 1 2 3 255 0 0\n");
  expect_unit_square(read_mesh(path));
}

TEST(PlyReader, reads_ascii_with_extra_properties_and_elements) {
  TempDir dir;
  const std::string path =
      dir.write("a.ply", std::string(kPlyHeaderAscii) + "0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n4 0 1 2 3\n0 1\n");
  expect_unit_square(read_mesh(path));
}

TEST(PlyReader, reads_binary_little_and_big_endian_with_labels) {
  for (const bool big : {false, true}) {
    TempDir dir;
    const std::string path = dir.write("b.ply", binary_ply(big));
    const Mesh m = read_mesh(path);
    expect_unit_square(m);
    EXPECT_EQ(m.labels, (std::vector<std::string>{"lid", "lid"})) << (big ? "big endian" : "little endian");
  }
}

TEST(StlReader, reads_ascii_and_merges_coincident_corners) {
  TempDir dir;
  const std::string path = dir.write("a.stl",
                                     "solid square\n"
                                     " facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
                                     "   vertex 1 1 0\n  endloop\n endfacet\n"
                                     " facet normal 0 0 1\n  outer loop\n   vertex -0 0 0\n   vertex 1 1 0\n"
                                     "   vertex 0 1 0\n  endloop\n endfacet\n"
                                     "endsolid square\n");
  const Mesh m = read_mesh(path);
  ASSERT_EQ(m.V.rows(), 4);
  ASSERT_EQ(m.F.rows(), 2);
  EXPECT_EQ(m.F.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(m.F.row(1), Eigen::RowVector3i(0, 2, 3));
}

TEST(StlReader, reads_binary_even_when_the_header_starts_with_solid) {
  TempDir dir;
  std::string bytes = binary_stl_two_triangles();
  const Mesh plain = read_mesh(dir.write("b.stl", bytes));
  bytes.replace(0, 5, "solid");
  const Mesh tricky = read_mesh(dir.write("c.stl", bytes));
  for (const Mesh* m : {&plain, &tricky}) {
    ASSERT_EQ(m->V.rows(), 4);
    ASSERT_EQ(m->F.rows(), 2);
    EXPECT_EQ(m->F.row(1), Eigen::RowVector3i(0, 2, 3));
  }
}

namespace {

// One triangle (0,0,0) (1,0,0) (0,1,0) with uint8 indices, in a buffer.
int add_triangle_mesh(tinygltf::Model& model, const std::string& name, int mode = TINYGLTF_MODE_TRIANGLES) {
  const float positions[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  // As a strip, 0 1 2 3 covers the square; as a fan, 0 1 3 2 does.
  std::uint8_t indices[] = {0, 1, 2, 3};
  if (mode == TINYGLTF_MODE_TRIANGLE_FAN) std::swap(indices[2], indices[3]);
  if (model.buffers.empty()) model.buffers.emplace_back();
  auto& data = model.buffers[0].data;
  const std::size_t p_off = data.size();
  data.insert(data.end(), reinterpret_cast<const unsigned char*>(positions),
              reinterpret_cast<const unsigned char*>(positions) + sizeof positions);
  const std::size_t i_off = data.size();
  data.insert(data.end(), indices, indices + sizeof indices);
  while (data.size() % 4 != 0) data.push_back(0);
  tinygltf::BufferView pv;
  pv.buffer = 0;
  pv.byteOffset = p_off;
  pv.byteLength = sizeof positions;
  tinygltf::BufferView iv;
  iv.buffer = 0;
  iv.byteOffset = i_off;
  iv.byteLength = sizeof indices;
  model.bufferViews.push_back(pv);
  model.bufferViews.push_back(iv);
  tinygltf::Accessor pa;
  pa.bufferView = static_cast<int>(model.bufferViews.size()) - 2;
  pa.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  pa.type = TINYGLTF_TYPE_VEC3;
  pa.count = 4;
  pa.minValues = {0, 0, 0};
  pa.maxValues = {1, 1, 0};
  tinygltf::Accessor ia;
  ia.bufferView = pa.bufferView + 1;
  ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  ia.type = TINYGLTF_TYPE_SCALAR;
  ia.count = mode == TINYGLTF_MODE_TRIANGLES ? 3 : 4;
  model.accessors.push_back(pa);
  model.accessors.push_back(ia);
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = static_cast<int>(model.accessors.size()) - 2;
  prim.indices = static_cast<int>(model.accessors.size()) - 1;
  prim.mode = mode;
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(prim);
  model.meshes.push_back(mesh);
  return static_cast<int>(model.meshes.size()) - 1;
}

void save(const tinygltf::Model& model, const std::string& path, bool binary) {
  tinygltf::TinyGLTF writer;
  ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, path, /*embedImages=*/false, /*embedBuffers=*/true,
                                          /*prettyPrint=*/true, binary));
}

}  // namespace

TEST(GltfReader, bakes_translated_and_scaled_child_transforms_into_positions) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  const int mesh = add_triangle_mesh(model, "tri");
  tinygltf::Node root;
  root.name = "root";
  root.translation = {10, 0, 0};
  root.children = {1};
  root.mesh = mesh;
  tinygltf::Node child;
  child.name = "child";
  child.translation = {0, 5, 0};
  child.scale = {2, 2, 2};
  child.mesh = mesh;
  model.nodes = {root, child};
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  TempDir dir;
  for (const bool binary : {false, true}) {
    const std::string path = dir.file(binary ? "t.glb" : "t.gltf");
    save(model, path, binary);
    const Mesh m = read_mesh(path);
    ASSERT_EQ(m.F.rows(), 2);
    ASSERT_EQ(m.V.rows(), 8);
    EXPECT_EQ(m.labels, (std::vector<std::string>{"root", "child"}));
    // Root vertex 1 = (1,0,0) + (10,0,0); child vertex 1 = root translation + child translation + 2 * (1,0,0).
    EXPECT_EQ(m.V.row(m.F(0, 1)), Eigen::RowVector3d(11, 0, 0));
    EXPECT_EQ(m.V.row(m.F(1, 1)), Eigen::RowVector3d(12, 5, 0));
    EXPECT_EQ(m.V.row(m.F(1, 2)), Eigen::RowVector3d(10, 7, 0));
  }
}

TEST(GltfReader, uses_matrix_rotation_and_falls_back_to_mesh_then_index_names) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  const int named = add_triangle_mesh(model, "named-mesh");
  const int anonymous = add_triangle_mesh(model, "");
  tinygltf::Node a;  // column-major matrix: translate by (0, 0, 3)
  a.matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 3, 1};
  a.mesh = named;
  tinygltf::Node b;  // 90 degrees about z: (1,0,0) -> (0,1,0)
  b.rotation = {0, 0, std::sqrt(0.5), std::sqrt(0.5)};
  b.mesh = anonymous;
  model.nodes = {a, b};
  tinygltf::Scene scene;
  scene.nodes = {0, 1};
  model.scenes.push_back(scene);

  TempDir dir;
  const std::string path = dir.file("m.gltf");
  save(model, path, false);
  const Mesh m = read_mesh(path);
  ASSERT_EQ(m.F.rows(), 2);
  EXPECT_EQ(m.labels, (std::vector<std::string>{"named-mesh", "node-1"}));
  EXPECT_EQ(m.V.row(m.F(0, 1)), Eigen::RowVector3d(1, 0, 3));
  EXPECT_NEAR(m.V(m.F(1, 1), 0), 0.0, 1e-12);
  EXPECT_NEAR(m.V(m.F(1, 1), 1), 1.0, 1e-12);
}

TEST(GltfReader, converts_strips_and_fans_keeping_winding) {
  for (const int mode : {TINYGLTF_MODE_TRIANGLE_STRIP, TINYGLTF_MODE_TRIANGLE_FAN}) {
    tinygltf::Model model;
    model.asset.version = "2.0";
    add_triangle_mesh(model, "quad", mode);
    tinygltf::Node node;
    node.mesh = 0;
    model.nodes = {node};
    tinygltf::Scene scene;
    scene.nodes = {0};
    model.scenes.push_back(scene);
    TempDir dir;
    const std::string path = dir.file("s.glb");
    save(model, path, true);
    const Mesh m = read_mesh(path);
    ASSERT_EQ(m.F.rows(), 2);
    // The strip 0 1 2 3 is (0,1,2) (2,1,3); the fan 0 1 3 2 is (0,1,3) (0,3,2). All wind counter-clockwise in z.
    for (Eigen::Index f = 0; f < 2; ++f) {
      const Eigen::RowVector3d a = m.V.row(m.F(f, 0));
      const Eigen::RowVector3d n = (m.V.row(m.F(f, 1)) - a).cross(m.V.row(m.F(f, 2)) - a);
      EXPECT_GT(n.z(), 0) << "mode " << mode << " triangle " << f;
    }
  }
}

TEST(PlyReader, label_without_name_comment_reads_as_its_number) {
  TempDir dir;
  const std::string path = dir.write("n.ply",
                                     "ply\nformat ascii 1.0\ncomment label 1 lid\nelement vertex 3\nproperty float x\n"
                                     "property float y\nproperty float z\nelement face 2\n"
                                     "property list uchar int vertex_indices\nproperty uchar label\nend_header\n"
                                     "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 4\n3 0 2 1 1\n");
  EXPECT_EQ(read_mesh(path).labels, (std::vector<std::string>{"4", "lid"}));
}

TEST(GltfReader, mirroring_transform_keeps_faces_outward) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  add_triangle_mesh(model, "tri");
  tinygltf::Node node;
  node.scale = {-1, 1, 1};
  node.mesh = 0;
  model.nodes = {node};
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  TempDir dir;
  const std::string path = dir.file("mirror.gltf");
  save(model, path, false);
  const Mesh m = read_mesh(path);
  ASSERT_EQ(m.F.rows(), 1);
  EXPECT_EQ(m.V.row(m.F(0, 1)).x() + m.V.row(m.F(0, 2)).x(), -1.0);  // (1,0,0) went to (-1,0,0)
  const Eigen::RowVector3d a = m.V.row(m.F(0, 0));
  const Eigen::RowVector3d n = (m.V.row(m.F(0, 1)) - a).cross(m.V.row(m.F(0, 2)) - a);
  EXPECT_GT(n.z(), 0);  // the unmirrored triangle faces +z; a mirror in x must not flip it
}
