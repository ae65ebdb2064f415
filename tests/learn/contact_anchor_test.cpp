#include <gtest/gtest.h>

#include "cohandle/learn/anchors.h"
#include "cohandle/learn/contact_graph.h"
#include "learn_fixture.h"

using namespace cohandle;

TEST(ContactGraph, surfaces_touch_within_the_distance_only) {
  std::mt19937 rng(1);
  const learn_test::Part a = learn_test::make_box({0, 0, 0}, {0.1, 0.1, 0.1});
  const learn_test::Part b = learn_test::make_box({0.205, 0, 0}, {0.1, 0.1, 0.1});  // 5e-3 gap along x
  const Surface a_px = learn_test::make_surface(a, 0, 0, "a", 0, rng);  // +x of a
  const Surface b_mx = learn_test::make_surface(b, 1, 1, "b", 0, rng);  // -x of b
  const Surface a_mx = learn_test::make_surface(a, 1, 0, "a", 0, rng);
  EXPECT_TRUE(surfaces_touch(a.mesh, a_px, b.mesh, b_mx, 0.01));
  EXPECT_FALSE(surfaces_touch(a.mesh, a_px, b.mesh, b_mx, 0.001));
  EXPECT_FALSE(surfaces_touch(a.mesh, a_mx, b.mesh, b_mx, 0.01));
  // Adjacent sides of one box share an edge.
  const Surface a_py = learn_test::make_surface(a, 2, 0, "a", 0, rng);
  EXPECT_TRUE(surfaces_touch(a.mesh, a_px, a.mesh, a_py, 0.0));
}

TEST(Anchors, merged_mirror_cluster_falls_back_to_the_farthest_handle) {
  // One cluster holding both front wheels' radial surfaces: no distinct pair.
  learn_test::Fixture fx = learn_test::make_cars(4);
  const int left = fx.cluster_of_name.at("wheel-front-left:radial");
  const int right = fx.cluster_of_name.at("wheel-front-right:radial");
  for (int& c : fx.clustering.cluster) {
    if (c == right) c = left;
  }
  const LearnResult r = learn_test::learn(fx);
  const int merged = learn_test::handle_index(r.model, "wheel-front-left:radial");
  ASSERT_GE(merged, 0);
  EXPECT_EQ(r.model.handles[merged].instances.size(), 8u);
  EXPECT_EQ(r.model.handles[merged].symmetric_pair, -1);
  EXPECT_GE(r.model.anchors[merged], 0);
  EXPECT_NE(r.model.anchors[merged], merged);
}

TEST(Anchors, farthest_handle_in_centroid_and_normal) {
  std::vector<Handle> h(3);
  h[0].centroid = {0, 0, 0};
  h[0].normal = {0, 0, 1};
  h[1].centroid = {0.1, 0, 0};
  h[1].normal = {0, 0, 1};
  h[2].centroid = {0.1, 0, 0};
  h[2].normal = {0, 0, -1};
  const std::vector<int> a = choose_anchors(h);
  EXPECT_EQ(a[0], 2);
  EXPECT_EQ(a[1], 2);
  EXPECT_EQ(a[2], 0);
  EXPECT_EQ(choose_anchors({Handle{}}), std::vector<int>{-1});
}
