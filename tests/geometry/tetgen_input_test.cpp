// The volumes of primitive_mesh are meant as TetGen input: TetGen itself accepts them.
#include <gtest/gtest.h>

#include "cohandle/geometry/primitive_mesh.h"
#include "geometry/geometry_test_support.h"

#ifdef COHANDLE_TEST_HAVE_TETGEN
#define TETLIBRARY
#include <tetgen.h>
#endif

using namespace cohandle;

namespace {

#ifdef COHANDLE_TEST_HAVE_TETGEN
// Tetrahedralises the closed surface `mesh` as a piecewise linear complex; returns the
// number of tetrahedra, or -1 when TetGen refuses the input (it throws its exit code).
// TetGen 1.5.0 may crash on its own error path (it frees its memory twice), so only valid
// input is given to it here; check_closed_volume_test covers the invalid cases.
int tetrahedra_of(const Mesh& mesh) {
  tetgenio in;
  tetgenio out;
  in.numberofpoints = static_cast<int>(mesh.V.rows());
  in.pointlist = new REAL[static_cast<std::size_t>(3 * mesh.V.rows())];
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    for (int k = 0; k < 3; ++k) in.pointlist[3 * v + k] = mesh.V(v, k);
  }
  in.numberoffacets = static_cast<int>(mesh.F.rows());
  in.facetlist = new tetgenio::facet[static_cast<std::size_t>(mesh.F.rows())];
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    tetgenio::init(&facet);
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&facet.polygonlist[0]);
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) facet.polygonlist[0].vertexlist[k] = mesh.F(f, k);
  }
  char mesh_switches[] = "pQ";
  try {
    tetgenio meshed;
    tetrahedralize(mesh_switches, &in, &meshed);
    return meshed.numberoftetrahedra;
  } catch (int) {
    return -1;
  }
}
#endif

}  // namespace

TEST(TetgenInput, tetgen_meshes_every_primitive_volume) {
#ifndef COHANDLE_TEST_HAVE_TETGEN
  GTEST_SKIP() << "TetGen (libtet1.5-dev) was not found when configuring";
#else
  std::vector<Mesh> volumes;
  volumes.push_back(box_mesh(test::make_box({0.1, 0.2, 0.3}, {0.4, 0.2, 0.1}, test::rotation(20.0, {1, 2, 3}))).mesh);
  volumes.push_back(box_mesh(test::make_box({0, 0, 0}, {0.5, 0.5, 0.005}, Eigen::Matrix3d::Identity())).mesh);
  volumes.push_back(cylinder_mesh(test::make_cylinder({0, 0, 0}, {1, 0, 0}, 0.3, 0.05), 32).mesh);
  volumes.push_back(cylinder_mesh(test::make_cylinder({0.2, 0, 0}, {0.2, 1, 0.1}, 0.05, 1.0), 256).mesh);
  Sphere ball;
  ball.radius = 0.2;
  volumes.push_back(sphere_mesh(ball, 2).mesh);
  for (std::size_t i = 0; i < volumes.size(); ++i) EXPECT_GT(tetrahedra_of(volumes[i]), 0) << "volume " << i;

#endif
}
