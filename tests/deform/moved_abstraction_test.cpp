// moved_abstraction: a deform request applied to the handle volumes themselves.
#include <gtest/gtest.h>

#include "cohandle/deform/moved_abstraction.h"
#include "cohandle/error.h"

using namespace cohandle;

namespace {

// One segment: a unit tetrahedron whose faces 0-1 are surface "a", faces 2-3 surface "b".
Abstraction tetrahedron() {
  Abstraction a;
  a.shape_id = "s";
  SegmentAbstraction seg;
  seg.segment = 0;
  seg.volume.V.resize(4, 3);
  seg.volume.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  seg.volume.F.resize(4, 3);
  seg.volume.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  Surface s1, s2;
  s1.name = "seg:a";
  s1.faces = {0};
  s2.name = "seg:b";
  s2.faces = {3};
  seg.surfaces = {s1, s2};
  a.segments.push_back(seg);
  return a;
}

TEST(MovedAbstraction, TargetsMoveTheirSurfacesVerticesAndNothingElse) {
  const Abstraction a = tetrahedron();
  DeformRequest request;
  SurfaceTarget t;
  t.segment_index = 0;
  t.surface = 0;  // face 0: vertices 0, 2, 1
  t.transform = Eigen::Translation3d(0, 0, -1) * Eigen::Affine3d::Identity();
  request.targets.push_back(t);
  const Abstraction moved = moved_abstraction(a, request);
  EXPECT_TRUE(moved.segments[0].volume.V.row(0).isApprox(Eigen::RowVector3d(0, 0, -1)));
  EXPECT_TRUE(moved.segments[0].volume.V.row(1).isApprox(Eigen::RowVector3d(1, 0, -1)));
  EXPECT_TRUE(moved.segments[0].volume.V.row(3).isApprox(Eigen::RowVector3d(0, 0, 1)));  // not on surface a
  EXPECT_EQ(moved.segments[0].volume.F, a.segments[0].volume.F);

  // A later target wins on shared vertices; explicit vertex targets win over the transform.
  SurfaceTarget u;
  u.segment_index = 0;
  u.surface = 1;  // face 3: vertices 1, 2, 3
  u.transform = Eigen::Affine3d(Eigen::Scaling(2.0));
  u.vertex_targets = {{3, Eigen::Vector3d(5, 5, 5)}};
  request.targets.push_back(u);
  const Abstraction both = moved_abstraction(a, request);
  EXPECT_TRUE(both.segments[0].volume.V.row(0).isApprox(Eigen::RowVector3d(0, 0, -1)));
  EXPECT_TRUE(both.segments[0].volume.V.row(1).isApprox(Eigen::RowVector3d(2, 0, 0)));
  EXPECT_TRUE(both.segments[0].volume.V.row(3).isApprox(Eigen::RowVector3d(5, 5, 5)));
}

TEST(MovedAbstraction, OutOfRangeTargetsAreErrors) {
  const Abstraction a = tetrahedron();
  DeformRequest request;
  SurfaceTarget t;
  t.segment_index = 1;
  t.surface = 0;
  request.targets = {t};
  EXPECT_THROW(moved_abstraction(a, request), InputError);
  request.targets[0].segment_index = 0;
  request.targets[0].surface = 2;
  EXPECT_THROW(moved_abstraction(a, request), InputError);
  request.targets[0].surface = 0;
  request.targets[0].vertex_targets = {{4, Eigen::Vector3d::Zero()}};
  EXPECT_THROW(moved_abstraction(a, request), InputError);
}

}  // namespace
