// Our OFF, PLY and STL parsers against CGAL's polygon-soup readers on valid files: both must
// give the same triangles, corner by corner. (CGAL is only the reference here; see docs/io.md
// for why the library does not use it.) This is the only file of the io concept that includes CGAL.
#include <array>
#include <cstdint>
#include <set>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>
#include <gtest/gtest.h>

#include "cohandle/io/mesh_io.h"
#include "io/binary_bytes.h"
#include "io/io_test_support.h"

using namespace cohandle;
using cohandle_io_test::BinaryBytes;
using cohandle_io_test::TempDir;

namespace {

using Point = CGAL::Epick::Point_3;
using Corners = std::array<double, 9>;

// Triangles as corner coordinates, so vertex numbering (STL merging) does not matter. Polygons
// from CGAL are fanned from their first corner, as ours are when convex.
std::multiset<Corners> cgal_triangles(const std::vector<Point>& points,
                                      const std::vector<std::vector<std::size_t>>& polygons) {
  std::multiset<Corners> out;
  for (const auto& polygon : polygons) {
    for (std::size_t i = 1; i + 1 < polygon.size(); ++i) {
      Corners c{};
      const std::size_t corners[3] = {polygon[0], polygon[i], polygon[i + 1]};
      for (int k = 0; k < 3; ++k) {
        c[3 * k] = points[corners[k]].x();
        c[3 * k + 1] = points[corners[k]].y();
        c[3 * k + 2] = points[corners[k]].z();
      }
      out.insert(c);
    }
  }
  return out;
}

std::multiset<Corners> our_triangles(const Mesh& mesh) {
  std::multiset<Corners> out;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    Corners c{};
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 3; ++d) c[3 * k + d] = mesh.V(mesh.F(f, k), d);
    }
    out.insert(c);
  }
  return out;
}

void expect_agreement(const std::string& path) {
  SCOPED_TRACE(path);
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  const std::string ext = path.substr(path.size() - 3);
  bool ok = false;
  if (ext == "off") ok = CGAL::IO::read_OFF(path, points, polygons);
  if (ext == "ply") ok = CGAL::IO::read_PLY(path, points, polygons);
  if (ext == "stl") ok = CGAL::IO::read_STL(path, points, polygons);
  ASSERT_TRUE(ok) << "CGAL rejects the fixture";
  const std::multiset<Corners> expected = cgal_triangles(points, polygons);
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(our_triangles(read_mesh(path)), expected);
}

Mesh sample_mesh() {
  Mesh m;
  m.V.resize(5, 3);
  m.V << 0.1, 0.2, 0.3, 1.0 / 3.0, 0, 0, 0, 1, 0, 1, 1, 1e-7, -2.5, 0.75, 3.25;
  m.F.resize(4, 3);
  m.F << 0, 1, 2, 1, 3, 2, 0, 2, 4, 2, 3, 4;
  m.labels = {"a", "b", "a", "c"};
  return m;
}

}  // namespace

TEST(CgalAgreement, off_with_mixed_polygons) {
  TempDir dir;
  expect_agreement(dir.write("m.off",
                             "OFF\n# comment\n6 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 1.5 0.25\n2 0.5 0\n"
                             "4 0 1 2 3\n3 3 2 4\n5 0 1 5 2 3\n"));
}

TEST(CgalAgreement, ply_written_by_us_and_big_endian_binary) {
  TempDir dir;
  const std::string ours = dir.file("ours.ply");
  write_ply(ours, sample_mesh());
  expect_agreement(ours);

  BinaryBytes b(/*big_endian=*/true);
  b.text("ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
         "property float z\nproperty uchar red\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n");
  const float p[4][3] = {{0, 0, 0}, {1.5f, 0, 0}, {1.5f, 1, 0.25f}, {0, 1, 0}};
  for (const auto& v : p) b.put<float>(v[0]).put<float>(v[1]).put<float>(v[2]).put<std::uint8_t>(200);
  b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(1).put<std::int32_t>(2);
  b.put<std::uint8_t>(3).put<std::int32_t>(0).put<std::int32_t>(2).put<std::int32_t>(3);
  expect_agreement(dir.write("be.ply", b.str()));
}

TEST(CgalAgreement, ascii_and_binary_stl) {
  TempDir dir;
  expect_agreement(dir.write("a.stl",
                             "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0.5\n"
                             "endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0.5\n"
                             "vertex 0 1 0\nendloop\nendfacet\nendsolid s\n"));
  BinaryBytes b;
  b.text(std::string(80, 'x')).put<std::uint32_t>(2);
  const float t[2][9] = {{0, 0, 0, 1, 0, 0, 1, 1, 0.5f}, {0, 0, 0, 1, 1, 0.5f, 0, 1, 0}};
  for (const auto& tri : t) {
    b.put<float>(0).put<float>(0).put<float>(1);
    for (float c : tri) b.put<float>(c);
    b.put<std::uint16_t>(0);
  }
  expect_agreement(dir.write("b.stl", b.str()));
}
