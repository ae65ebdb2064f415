#include "cohandle/learn/seed_clusters.h"

#include <map>
#include <set>

#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "learn/abstraction_fixture.h"

namespace cohandle {
namespace {

using test::car_abstractions;
using test::surface_name;

TEST(SeedClusters, list_surfaces_in_shape_segment_surface_order) {
  const auto abstractions = car_abstractions(2, 2);
  const auto surfaces = list_surfaces(abstractions);
  ASSERT_EQ(surfaces.size(), 2u * (6 + 2 * 3));
  EXPECT_EQ(surfaces[0].shape, 0);
  EXPECT_EQ(surfaces[0].segment, 0);
  EXPECT_EQ(surfaces[0].surface, 0);
  EXPECT_EQ(surfaces[6].segment, 1);
  EXPECT_EQ(surfaces[6].surface, 0);
  EXPECT_EQ(surfaces[12].shape, 1);
}

TEST(SeedClusters, join_corresponding_surfaces_across_shapes) {
  const auto abstractions = car_abstractions(5);
  const auto surfaces = list_surfaces(abstractions);
  int count = 0;
  const auto seed = seed_clusters(abstractions, surfaces, SeedOptions(), 2, &count);
  ASSERT_EQ(seed.size(), surfaces.size());
  std::map<std::string, std::set<int>> seeds_of_name;
  std::map<int, std::set<std::string>> names_of_seed;
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    seeds_of_name[surface_name(abstractions, surfaces[i])].insert(seed[i]);
    names_of_seed[seed[i]].insert(surface_name(abstractions, surfaces[i]));
  }
  EXPECT_EQ(count, 6 + 4 * 3);
  for (const auto& [name, seeds] : seeds_of_name) EXPECT_EQ(seeds.size(), 1u) << name;
  for (const auto& [id, names] : names_of_seed) EXPECT_EQ(names.size(), 1u) << id;
  // Ids are numbered in order of first appearance.
  EXPECT_EQ(seed[0], 0);
  int next = 0;
  for (int s : seed) {
    EXPECT_LE(s, next);
    if (s == next) ++next;
  }
}

TEST(SeedClusters, never_join_two_surfaces_of_one_abstraction) {
  // A threshold so loose that every pair passes: seeds may then hold at most one surface of
  // each abstraction, so a box's six faces can never collapse into one seed.
  const auto abstractions = car_abstractions(4, 2);
  const auto surfaces = list_surfaces(abstractions);
  SeedOptions options;
  options.distance_factor = 100.0;
  int count = 0;
  const auto seed = seed_clusters(abstractions, surfaces, options, 1, &count);
  std::set<std::tuple<int, int, int>> seen;  // (seed, shape, segment)
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    EXPECT_TRUE(seen.insert({seed[i], surfaces[i].shape, surfaces[i].segment}).second)
        << surface_name(abstractions, surfaces[i]) << " of shape " << surfaces[i].shape;
  }
  // Loose joins still match every surface to one of each other shape: one seed per surface
  // of a single abstraction.
  EXPECT_EQ(count, 6 + 2 * 3);
}

// One segment name, a box in one shape and a y-axis cylinder in the other: after the bounding
// boxes are aligned, only the cylinder's caps lie near the box's ±y faces.
std::vector<Abstraction> box_and_cylinder() {
  std::vector<Abstraction> abstractions(2);
  abstractions[0].segments.push_back(
      test::box_segment(0, "part", Eigen::Vector3d(-0.2, -0.1, -0.3), Eigen::Vector3d(0.2, 0.1, 0.3)));
  abstractions[1].segments.push_back(test::cylinder_segment(0, "part", Eigen::Vector3d::Zero(), 0.1, 0.3));
  return abstractions;
}

TEST(SeedClusters, threshold_of_eq1_decides_which_surfaces_join) {
  const auto abstractions = box_and_cylinder();
  const auto surfaces = list_surfaces(abstractions);
  int count = 0;
  const auto seed = seed_clusters(abstractions, surfaces, SeedOptions(), 1, &count);
  EXPECT_EQ(count, 6 + 3 - 2);
  EXPECT_EQ(seed[2], seed[6]);  // box -y with cylinder -y cap
  EXPECT_EQ(seed[3], seed[7]);  // box +y with cylinder +y cap
  for (int box_face : {0, 1, 4, 5}) EXPECT_NE(seed[static_cast<std::size_t>(box_face)], seed[8]);

  SeedOptions tight;
  tight.distance_factor = 1e-3;
  seed_clusters(abstractions, surfaces, tight, 1, &count);
  EXPECT_EQ(count, 9);
}

TEST(SeedClusters, same_result_for_any_thread_count) {
  const auto abstractions = car_abstractions(4);
  const auto surfaces = list_surfaces(abstractions);
  int a = 0, b = 0;
  EXPECT_EQ(seed_clusters(abstractions, surfaces, SeedOptions(), 1, &a),
            seed_clusters(abstractions, surfaces, SeedOptions(), 3, &b));
  EXPECT_EQ(a, b);
}

TEST(SeedClusters, segments_of_different_names_are_not_joined) {
  // Two wheels of identical geometry but different segment names stay in different seeds.
  std::vector<Abstraction> abstractions(2);
  abstractions[0].segments.push_back(test::cylinder_segment(1, "a", Eigen::Vector3d::Zero(), 0.1, 0.05));
  abstractions[1].segments.push_back(test::cylinder_segment(2, "b", Eigen::Vector3d::Zero(), 0.1, 0.05));
  const auto surfaces = list_surfaces(abstractions);
  int count = 0;
  seed_clusters(abstractions, surfaces, SeedOptions(), 1, &count);
  EXPECT_EQ(count, 6);
}

TEST(SeedClusters, surfaces_without_faces_use_their_samples) {
  auto abstractions = car_abstractions(3, 0);
  for (Abstraction& a : abstractions) {
    for (Surface& s : a.segments[0].surfaces) s.faces.clear();
  }
  const auto surfaces = list_surfaces(abstractions);
  int count = 0;
  const auto seed = seed_clusters(abstractions, surfaces, SeedOptions(), 1, &count);
  EXPECT_EQ(count, 6);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(seed[i], seed[i + 6]);
}

TEST(SeedClusters, rejects_invalid_options_and_references) {
  const auto abstractions = car_abstractions(2, 0);
  auto surfaces = list_surfaces(abstractions);
  SeedOptions options;
  options.samples_per_surface = 2;
  std::string why;
  EXPECT_FALSE(options.is_valid(&why));
  EXPECT_NE(why.find("samples_per_surface"), std::string::npos);
  int count = 0;
  EXPECT_THROW(seed_clusters(abstractions, surfaces, options, 1, &count), InputError);
  surfaces.push_back({0, 0, 17});
  EXPECT_THROW(seed_clusters(abstractions, surfaces, SeedOptions(), 1, &count), InputError);
}

TEST(SeedClusters, empty_input_has_no_seeds) {
  int count = -1;
  EXPECT_TRUE(seed_clusters({}, {}, SeedOptions(), 1, &count).empty());
  EXPECT_EQ(count, 0);
}

}  // namespace
}  // namespace cohandle
