#include <gtest/gtest.h>

#include "cohandle/segment/weld_vertices.h"

using namespace cohandle;

TEST(WeldVertices, welds_to_the_first_copy_within_tolerance) {
  MatrixX3d V(5, 3);
  V << 0, 0, 0,  //
      1, 0, 0,   //
      1e-7, 0, 0,  //
      1, 0, 1e-7,  //
      0, 0.1, 0;
  const std::vector<int> rep = weld_vertices(V, 1e-6);
  EXPECT_EQ(rep, (std::vector<int>{0, 1, 0, 1, 4}));
}

TEST(WeldVertices, zero_tolerance_welds_exact_copies_only) {
  MatrixX3d V(3, 3);
  V << 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5 + 1e-12;
  EXPECT_EQ(weld_vertices(V, 0.0), (std::vector<int>{0, 0, 2}));
}

TEST(WeldVertices, welds_across_cell_boundaries) {
  // Copies on either side of a grid cell boundary of the tolerance's size.
  MatrixX3d V(2, 3);
  V << 0.99e-3, 0, 0, 1.01e-3, 0, 0;
  EXPECT_EQ(weld_vertices(V, 1e-3), (std::vector<int>{0, 0}));
  EXPECT_NEAR(bounding_box_diagonal(V), 0.02e-3, 1e-12);
}
