// The symmetry figures: mirrored segment pairs, before and after a deformation.
#include <gtest/gtest.h>

#include "cohandle/deform/symmetry_figures.h"
#include "cohandle/error.h"

using namespace cohandle;

namespace {

// Two triangles, segment 0 at x in [0.1, 0.3] and its mirror image, segment 1, at x in [-0.3, -0.1].
Mesh pair_mesh() {
  Mesh m;
  m.V.resize(6, 3);
  m.V << 0.1, 0, 0, 0.3, 0, 0, 0.2, 0.2, 0.1,  //
      -0.1, 0, 0, -0.3, 0, 0, -0.2, 0.2, 0.1;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 3, 5, 4;
  return m;
}

}  // namespace

TEST(SymmetryFigures, a_mirrored_pair_has_no_error_and_a_moved_side_has_its_displacement) {
  const Mesh m = pair_mesh();
  const std::vector<int> segments = {0, 1};
  const std::vector<std::pair<int, int>> pairs = {{0, 1}};
  EXPECT_NEAR(symmetry_error(m, segments, pairs, m.V), 0.0, 1e-15);
  MatrixX3d moved = m.V;
  moved.row(0).y() += 0.05;
  moved.row(1).y() += 0.05;
  moved.row(2).y() += 0.05;  // segment 0 lifted by 0.05: its centroid is 0.05 from the mirror image
  nlohmann::json figures;
  const double change = add_symmetry_figures(m, segments, pairs, moved, figures);
  EXPECT_NEAR(change, 0.05, 1e-12);
  EXPECT_NEAR(figures["symmetry_error_after"].get<double>(), 0.05, 1e-12);
  EXPECT_NEAR(figures["symmetry_error_before"].get<double>(), 0.0, 1e-15);
  // A wider side: its extent along x differs by the stretch.
  MatrixX3d wide = m.V;
  wide(1, 0) = 0.4;
  EXPECT_GE(symmetry_error(m, segments, pairs, wide), 0.1 - 1e-12);
  // Without pairs there is nothing to keep.
  EXPECT_EQ(symmetry_error(m, segments, {}, moved), 0.0);
  EXPECT_THROW(symmetry_error(m, {0}, pairs, m.V), InputError);
}

TEST(SymmetryFigures, a_segment_that_is_its_own_mirror_image_must_stay_centred_on_the_plane) {
  // One segment across x = 0: the two triangles of pair_mesh() as one part.
  const Mesh m = pair_mesh();
  const std::vector<int> one = {0, 0};
  EXPECT_NEAR(symmetry_error(m, one, {}, m.V), 0.0, 1e-15);
  MatrixX3d grown = m.V;
  grown.col(0) *= 1.5;  // a symmetric edit: still centred
  EXPECT_NEAR(symmetry_error(m, one, {}, grown), 0.0, 1e-15);
  MatrixX3d shifted = m.V;
  shifted(1, 0) += 0.06;  // one corner moved outward: the box centre moves by 0.03, the centroid by 0.01
  EXPECT_NEAR(symmetry_error(m, one, {}, shifted), 0.03, 1e-12);
  // A part off the plane at rest (segment 0 of two) is neither paired nor self-mirrored.
  EXPECT_EQ(symmetry_error(m, {0, 1}, {}, shifted), 0.0);
}
