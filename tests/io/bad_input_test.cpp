// Every malformed input must be an InputError naming the file and, for line-based formats, the
// line of the problem.
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <limits>

#include <gtest/gtest.h>

#include "cohandle/io/mesh_io.h"
#include "io/binary_bytes.h"
#include "io/io_test_support.h"

using namespace cohandle;
using cohandle_io_test::BinaryBytes;
using cohandle_io_test::expect_input_error;
using cohandle_io_test::TempDir;

namespace {

struct BadFile {
  const char* name;      ///< file name; its extension picks the reader
  std::string contents;
  int line;              ///< expected line, 0 when the format has none to give
  const char* mentions;  ///< text the message must contain
};

void expect_all_rejected(const std::vector<BadFile>& cases) {
  TempDir dir;
  for (const BadFile& c : cases) {
    SCOPED_TRACE(std::string(c.name) + ": " + c.contents.substr(0, 60));
    const std::string path = dir.write(c.name, c.contents);
    const std::string message = expect_input_error([&] { read_mesh(path); }, path, c.line);
    EXPECT_NE(message.find(c.mentions), std::string::npos) << message;
  }
}

const std::string kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
const std::string kPlyAscii =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";  // 9 header lines

std::string ply_binary(const std::vector<float>& xyz, const std::vector<std::vector<std::int32_t>>& faces,
                       std::size_t declared_faces) {
  BinaryBytes b;
  b.text("ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(xyz.size() / 3) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(declared_faces) +
         "\nproperty list uchar int vertex_indices\nend_header\n");
  for (float c : xyz) b.put<float>(c);
  for (const auto& f : faces) {
    b.put<std::uint8_t>(static_cast<std::uint8_t>(f.size()));
    for (std::int32_t i : f) b.put<std::int32_t>(i);
  }
  return b.str();
}

std::string stl_binary(float corner, std::uint32_t declared) {
  BinaryBytes b;
  b.text(std::string(80, '\0')).put<std::uint32_t>(declared);
  b.put<float>(0).put<float>(0).put<float>(1);
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, corner, 0};
  for (float c : xyz) b.put<float>(c);
  b.put<std::uint16_t>(0);
  return b.str();
}

std::string stl_ascii(const std::string& loop) {
  return "solid s\nfacet normal 0 0 1\nouter loop\n" + loop + "endloop\nendfacet\nendsolid s\n";
}

}  // namespace

TEST(BadInput, missing_unreadable_or_unknown_files) {
  TempDir dir;
  for (const char* name : {"none.obj", "none.off", "none.ply", "none.stl", "none.gltf", "none.glb"}) {
    const std::string path = dir.file(name);
    const std::string message = expect_input_error([&] { read_mesh(path); }, path, 0);
    EXPECT_NE(message.find("not found"), std::string::npos) << message;
  }
  const std::string folder = dir.file("folder.obj");
  std::filesystem::create_directories(folder);
  expect_input_error([&] { read_mesh(folder); }, folder, 0);
  const std::string unknown = dir.write("mesh.xyz", "1 2 3\n");
  const std::string message = expect_input_error([&] { read_mesh(unknown); }, unknown, 0);
  EXPECT_NE(message.find(".obj"), std::string::npos) << message;
  const std::string labels = dir.file("none.labels");
  expect_input_error([&] { read_labels(labels, 3); }, labels, 0);
}

TEST(BadInput, obj_errors_name_the_line) {
  expect_all_rejected({
      {"empty.obj", "# nothing\n" + kTriangle, 0, "no faces"},
      {"range.obj", kTriangle + "f 1 2 3\nf 1 2 9\n", 5, "vertex 9"},
      {"negative.obj", kTriangle + "f -4 -2 -1\n", 4, "only 3 vertices"},
      {"zero.obj", kTriangle + "\nf 0 1 2\n", 5, "start at 1"},
      {"nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", 2, "NaN"},
      {"inf.obj", "v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n", 3, "infinite"},
      {"overflow.obj", "v 0 0 1e999\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 1, "infinite"},
      {"word.obj", "v 0 zero 0\n", 1, "not a number"},
      {"short.obj", "v 0 0\n", 1, "expected 3"},
      {"degenerate.obj", kTriangle + "g a\nf 1 2 3\nf 1 2\n", 6, "at least 3"},
  });
}

TEST(BadInput, off_errors_name_the_line) {
  const std::string head = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  expect_all_rejected({
      {"empty.off", "OFF\n0 0 0\n", 0, "no faces"},
      {"range.off", head + "3 0 1 3\n", 6, "vertex 3"},
      {"nan.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", 4, "NaN"},
      {"few-vertices.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n", 2, "truncated"},
      {"few-faces.off", "OFF\n# counts\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", 3, "1 of the 2 faces"},
      {"degenerate.off", head + "2 0 1\n", 6, "at least 3"},
      {"short-face.off", head + "4 0 1 2\n", 6, "lists 3"},
      {"not-off.off", "PLY\n", 1, "first line"},
  });
}

TEST(BadInput, ply_errors_name_the_line_or_the_element) {
  const std::string good_vertices = "0 0 0\n1 0 0\n0 1 0\n";
  expect_all_rejected({
      {"empty.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n", 0, "no faces"},
      {"range.ply", kPlyAscii + good_vertices + "3 0 1 5\n", 13, "vertex 5"},
      {"nan.ply", kPlyAscii + "0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n", 11, "NaN"},
      {"few-faces.ply", kPlyAscii + good_vertices, 7, "truncated"},
      {"degenerate.ply", kPlyAscii + good_vertices + "2 0 1\n", 13, "at least 3"},
      {"extra.ply", kPlyAscii + good_vertices + "3 0 1 2 4\n", 13, "more than"},
      {"no-end.ply", "ply\nformat ascii 1.0\nelement vertex 3\n", 3, "end_header"},
      {"binary-range.ply", ply_binary({0, 0, 0, 1, 0, 0, 0, 1, 0}, {{0, 1, 2}, {0, 1, 3}}, 2), 0, "face 1 refers"},
      {"binary-nan.ply", ply_binary({0, 0, 0, std::nanf(""), 0, 0, 0, 1, 0}, {{0, 1, 2}}, 1), 0, "vertex 1"},
      {"binary-cut.ply", ply_binary({0, 0, 0, 1, 0, 0, 0, 1, 0}, {{0, 1, 2}}, 2), 0, "face 1"},
      {"float-indices.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                            "property float z\nelement face 1\nproperty list uchar float vertex_indices\nend_header\n" +
                                good_vertices + "3 0 1 2\n", 7, "integers"},
      {"binary-degenerate.ply", ply_binary({0, 0, 0, 1, 0, 0, 0, 1, 0}, {{0, 1}}, 1), 0, "face 0 has 2"},
  });
}

TEST(BadInput, stl_errors_name_the_line_or_the_triangle) {
  const float inf = std::numeric_limits<float>::infinity();
  expect_all_rejected({
      {"empty.stl", "solid nothing\nendsolid nothing\n", 0, "no faces"},
      {"empty-binary.stl", std::string(80, '\0') + std::string(4, '\0'), 0, "no faces"},
      {"nan.stl", stl_ascii("vertex 0 0 0\nvertex 1 0 0\nvertex 0 nan 0\n"), 6, "NaN"},
      {"degenerate.stl", stl_ascii("vertex 0 0 0\nvertex 1 0 0\n"), 2, "exactly 3"},
      {"cut.stl", "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n", 4, "truncated"},
      {"keyword.stl", "solid s\nfacet normal 0 0 1\nouter loop\nvertx 0 0 0\n", 4, "vertx"},
      {"binary-inf.stl", stl_binary(inf, 1), 0, "triangle 0"},
      {"binary-cut.stl", stl_binary(1, 2), 0, "declares 2 triangles"},
      {"binary-header.stl", std::string(40, '\0'), 0, "84-byte header"},
  });
}

TEST(BadInput, gltf_errors_name_the_file) {
  expect_all_rejected({
      {"junk.gltf", "{ not json", 0, "cannot parse glTF"},
      {"cut.glb", std::string("glTF\x02\x00\x00\x00", 8), 0, "cannot parse GLB"},
      {"nomesh.gltf", R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{}]})", 0, "no faces"},
  });
}

TEST(BadInput, gltf_index_out_of_range_and_nan_positions) {
  // One triangle: 3 float positions, then 3 uint16 indices; the data URI holds both.
  auto make = [](float y, std::uint16_t last_index, int position_count = 3) {
    BinaryBytes b;
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, y, 0};
    for (float c : p) b.put<float>(c);
    b.put<std::uint16_t>(0).put<std::uint16_t>(1).put<std::uint16_t>(last_index).put<std::uint16_t>(0);
    static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const std::string& raw = b.str();
    std::string base64;
    for (std::size_t i = 0; i < raw.size(); i += 3) {
      const std::uint32_t n = (static_cast<unsigned char>(raw[i]) << 16) |
                              (i + 1 < raw.size() ? static_cast<unsigned char>(raw[i + 1]) << 8 : 0) |
                              (i + 2 < raw.size() ? static_cast<unsigned char>(raw[i + 2]) : 0);
      base64 += alphabet[(n >> 18) & 63];
      base64 += alphabet[(n >> 12) & 63];
      base64 += i + 1 < raw.size() ? alphabet[(n >> 6) & 63] : '=';
      base64 += i + 2 < raw.size() ? alphabet[n & 63] : '=';
    }
    return std::string(R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"name":"n","mesh":0}],)") +
           R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],)" +
           R"("accessors":[{"bufferView":0,"componentType":5126,"count":)" + std::to_string(position_count) +
           R"(,"type":"VEC3"},)" +
           R"({"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],)" +
           R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":8}],)" +
           R"("buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,)" + base64 + R"("}]})";
  };
  TempDir dir;
  const std::string good = dir.write("good.gltf", make(1, 2));
  EXPECT_EQ(read_mesh(good).F.rows(), 1);  // the fixture itself is valid
  expect_all_rejected({
      {"range.gltf", make(1, 3), 0, "refers to vertex 3"},
      {"nan.gltf", make(std::nanf(""), 2), 0, "vertex 2 has a NaN"},
      {"overrun.gltf", make(1, 2, 4), 0, "past the end"},
  });
}

TEST(BadInput, truncated_glb_is_rejected) {
  TempDir dir;
  Mesh m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  const std::string whole = dir.file("whole.glb");
  write_glb(whole, m);
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 40u);
  const std::string cut = dir.write("cut.glb", bytes.substr(0, bytes.size() - 20));
  expect_input_error([&] { read_mesh(cut); }, cut, 0);
}

TEST(BadInput, labels_file_count_mismatch_names_both_counts) {
  TempDir dir;
  const std::string path = dir.write("m.labels", "# part per face\nbody\n\nwheel\nbody\n");
  EXPECT_EQ(read_labels(path, 3), (std::vector<std::string>{"body", "wheel", "body"}));
  const std::string message = expect_input_error([&] { read_labels(path, 4); }, path, 0);
  EXPECT_NE(message.find("3 labels"), std::string::npos) << message;
  EXPECT_NE(message.find("4 faces"), std::string::npos) << message;
}
