#include <gtest/gtest.h>

#include <stdexcept>

#include "cohandle/geometry/primitive_mesh.h"
#include "cohandle/geometry/segment_pieces.h"
#include "geometry_test_support.h"

using namespace cohandle;

namespace {

// Appends `part` to `mesh` (vertices and faces shifted).
void append(Mesh& mesh, const Mesh& part) {
  const Eigen::Index v0 = mesh.V.rows(), f0 = mesh.F.rows();
  mesh.V.conservativeResize(v0 + part.V.rows(), 3);
  mesh.V.bottomRows(part.V.rows()) = part.V;
  mesh.F.conservativeResize(f0 + part.F.rows(), 3);
  mesh.F.bottomRows(part.F.rows()) = (part.F.array() + static_cast<int>(v0)).matrix();
}

Mesh box(const Eigen::Vector3d& center, const Eigen::Vector3d& half) {
  return box_mesh(test::make_box(center, half, Eigen::Matrix3d::Identity())).mesh;
}

// The same mesh with every triangle given its own three vertices (a flat-shaded export).
Mesh split_vertices(const Mesh& mesh) {
  Mesh out;
  out.V.resize(3 * mesh.F.rows(), 3);
  out.F.resize(mesh.F.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      out.V.row(3 * f + k) = mesh.V.row(mesh.F(f, k));
      out.F(f, k) = static_cast<int>(3 * f + k);
    }
  }
  return out;
}

std::vector<int> range(int from, int to) {
  std::vector<int> out;
  for (int f = from; f < to; ++f) out.push_back(f);
  return out;
}

}  // namespace

TEST(SegmentPieces, two_separate_closed_meshes_are_two_pieces_larger_first) {
  Mesh mesh;
  append(mesh, box(Eigen::Vector3d(0, 0.6, 0), Eigen::Vector3d(0.3, 0.1, 0.5)));  // the cabin, smaller
  append(mesh, box(Eigen::Vector3d(0, 0.2, 0), Eigen::Vector3d(0.4, 0.2, 1.0)));  // the lower body
  const std::vector<std::vector<int>> pieces = segment_pieces(mesh.V, mesh.F, test::all_faces(mesh), 0.1);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_EQ(pieces[0], range(12, 24));
  EXPECT_EQ(pieces[1], range(0, 12));
}

TEST(SegmentPieces, small_components_join_the_nearest_piece) {
  Mesh mesh;
  append(mesh, box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.5, 0.5, 0.5)));
  append(mesh, box(Eigen::Vector3d(3, 0, 0), Eigen::Vector3d(0.55, 0.55, 0.55)));
  append(mesh, box(Eigen::Vector3d(2.3, 0, 0), Eigen::Vector3d(0.05, 0.05, 0.05)));  // a knob beside the second
  const std::vector<std::vector<int>> pieces = segment_pieces(mesh.V, mesh.F, test::all_faces(mesh), 0.1);
  ASSERT_EQ(pieces.size(), 2u);
  // The larger box first, with the knob's faces; then the first box.
  EXPECT_EQ(pieces[0], range(12, 36));
  EXPECT_EQ(pieces[1], range(0, 12));
}

TEST(SegmentPieces, vertices_split_along_creases_keep_one_piece) {
  const Mesh mesh = split_vertices(box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.5, 0.2, 0.1)));
  const std::vector<std::vector<int>> pieces = segment_pieces(mesh.V, mesh.F, test::all_faces(mesh), 0.1);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0], range(0, 12));
}

TEST(SegmentPieces, one_piece_when_only_one_component_reaches_the_share) {
  Mesh mesh;
  append(mesh, box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)));
  append(mesh, box(Eigen::Vector3d(3, 0, 0), Eigen::Vector3d(0.2, 0.2, 0.2)));  // 4 % of the area
  std::vector<int> faces = test::all_faces(mesh);
  EXPECT_EQ(segment_pieces(mesh.V, mesh.F, faces, 0.1).size(), 1u);
  EXPECT_EQ(segment_pieces(mesh.V, mesh.F, faces, 0.03).size(), 2u);
  // A subset of the faces is split on its own: only the faces asked for count.
  const std::vector<std::vector<int>> first = segment_pieces(mesh.V, mesh.F, range(0, 12), 0.03);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0], range(0, 12));
}

TEST(SegmentPieces, rejects_a_share_outside_the_range_and_no_faces) {
  const Mesh mesh = box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.5));
  EXPECT_THROW(segment_pieces(mesh.V, mesh.F, test::all_faces(mesh), 0.0), std::invalid_argument);
  EXPECT_THROW(segment_pieces(mesh.V, mesh.F, test::all_faces(mesh), 1.5), std::invalid_argument);
  EXPECT_THROW(segment_pieces(mesh.V, mesh.F, {}, 0.1), std::invalid_argument);
}
