// Both shipped clusterers, through the plugin host, on car-like fixture abstractions.
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/generate/generator.h"
#include "cohandle/learn/seed_clusters.h"
#include "cohandle/plugin/plugin_host.h"
#include "learn/abstraction_fixture.h"
#include "support/plugin_stages.h"

namespace cohandle {
namespace {

PluginHost& host() { return test::build_plugin_host(); }

std::shared_ptr<Clusterer> make(const std::string& name, const nlohmann::json& params = nlohmann::json::object()) {
  return test::make_stage<Clusterer>(host(), StageKind::Cluster, name, params);
}

struct Fixture {
  std::vector<Abstraction> abstractions = test::car_abstractions(6);
  Collection collection = test::fixture_collection(abstractions);
  Segmentation segmentation = test::fixture_segmentation(abstractions);
  ClusteringInput input = prepare_clustering(collection, segmentation, abstractions, SeedOptions(), 2);
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void expect_valid(const Clustering& c, const ClusteringInput& input) {
  ASSERT_EQ(c.surfaces.size(), input.surfaces.size());
  ASSERT_EQ(c.cluster.size(), input.surfaces.size());
  for (std::size_t i = 0; i < c.surfaces.size(); ++i) {
    EXPECT_EQ(c.surfaces[i].shape, input.surfaces[i].shape);
    EXPECT_EQ(c.surfaces[i].surface, input.surfaces[i].surface);
  }
  int next = 0;
  for (int id : c.cluster) {
    ASSERT_GE(id, 0);
    ASSERT_LE(id, next);  // compact, in order of first appearance
    if (id == next) ++next;
  }
  EXPECT_EQ(c.cluster_count, next);
  // Must-link: one cluster per seed.
  std::map<int, int> cluster_of_seed;
  for (std::size_t i = 0; i < c.cluster.size(); ++i) {
    auto [it, inserted] = cluster_of_seed.emplace(input.seed[i], c.cluster[i]);
    EXPECT_EQ(it->second, c.cluster[i]) << "seed " << input.seed[i];
  }
  for (int s : c.seed_clusters) EXPECT_LT(s, c.cluster_count);
}

class Clusterers : public ::testing::TestWithParam<std::string> {};

TEST_P(Clusterers, group_corresponding_surfaces_of_the_fixture_cars) {
  const Fixture& f = fixture();
  for (unsigned long long seed : {1ULL, 3ULL, 12345ULL}) {
    StageContext context;
    context.threads = 2;
    context.seed = seed;
    const Clustering c = make(GetParam())->cluster(f.input, context);
    expect_valid(c, f.input);
    std::set<int> top, radial, caps;
    std::map<std::string, int> body_cluster;
    for (std::size_t i = 0; i < c.surfaces.size(); ++i) {
      const std::string& name = test::surface_name(f.abstractions, f.input.surfaces[i]);
      if (name.rfind("body:", 0) == 0) body_cluster[name] = c.cluster[i];
      if (name == "body:+z") top.insert(c.cluster[i]);
      if (name.find(":radial") != std::string::npos) radial.insert(c.cluster[i]);
      if (name.rfind("wheel", 0) == 0 && name.find(":radial") == std::string::npos) caps.insert(c.cluster[i]);
    }
    EXPECT_EQ(top.size(), 1u);
    // The features carry position, so the mean shift keeps the four wheels' treads apart; the
    // mixture's BIC may pool treads of different wheels.
    if (GetParam() == "constrained-mean-shift") {
      EXPECT_EQ(radial.size(), 4u);
    }
    EXPECT_EQ(radial.count(*top.begin()), 0u);
    // Caps and treads of the wheels never share a cluster.
    for (int cap : caps) EXPECT_EQ(radial.count(cap), 0u);
    EXPECT_FALSE(c.seed_clusters.empty());
    // Differently oriented faces of the body stay apart, and apart from the treads.
    std::set<int> distinct;
    for (const auto& [name, id] : body_cluster) distinct.insert(id);
    EXPECT_EQ(distinct.size(), 6u);
    for (int r : radial) EXPECT_EQ(distinct.count(r), 0u);
  }
}

TEST_P(Clusterers, same_result_for_any_thread_count) {
  const Fixture& f = fixture();
  StageContext one, many;
  one.seed = many.seed = 11;
  many.threads = 3;
  auto stage = make(GetParam());
  const Clustering a = stage->cluster(f.input, one);
  const Clustering b = stage->cluster(f.input, many);
  EXPECT_EQ(a.cluster, b.cluster);
  EXPECT_EQ(a.seed_clusters, b.seed_clusters);
}

TEST_P(Clusterers, degenerate_input_gives_a_valid_clustering) {
  auto stage = make(GetParam());
  // One surface.
  const auto single = test::car_abstractions(1, 0);
  std::vector<Abstraction> one_surface = single;
  one_surface[0].segments[0].surfaces.resize(1);
  const Collection c1 = test::fixture_collection(one_surface);
  const Segmentation s1 = test::fixture_segmentation(one_surface);
  ClusteringInput input = prepare_clustering(c1, s1, one_surface, SeedOptions(), 1);
  Clustering r = stage->cluster(input, StageContext());
  expect_valid(r, input);
  EXPECT_EQ(r.cluster_count, 1);
  EXPECT_TRUE(r.seed_clusters.empty());

  // All features equal.
  const Fixture& f = fixture();
  ClusteringInput same = f.input;
  same.features.setConstant(0.25);
  r = stage->cluster(same, StageContext());
  expect_valid(r, same);
  EXPECT_EQ(r.cluster_count, 1);

  // Nothing at all.
  ClusteringInput empty;
  empty.features.resize(0, 15);
  r = stage->cluster(empty, StageContext());
  EXPECT_EQ(r.cluster_count, 0);
  EXPECT_TRUE(r.cluster.empty());
}

TEST_P(Clusterers, reject_inconsistent_input) {
  auto stage = make(GetParam());
  ClusteringInput bad = fixture().input;
  bad.features.conservativeResize(bad.features.rows(), 14);
  EXPECT_THROW(stage->cluster(bad, StageContext()), InputError);
  bad = fixture().input;
  bad.features(0, 0) = std::nan("");
  EXPECT_THROW(stage->cluster(bad, StageContext()), InputError);
  bad = fixture().input;
  bad.seed[0] = bad.seed_count;
  EXPECT_THROW(stage->cluster(bad, StageContext()), InputError);
}

INSTANTIATE_TEST_SUITE_P(Shipped, Clusterers, ::testing::Values("constrained-mean-shift", "gmm"),
                         [](const auto& info) { return info.param == "gmm" ? std::string("gmm") : std::string("mean_shift"); });

TEST(ClustererPlugins, describe_their_parameters) {
  const StageInfo* ms = host().find_stage(StageKind::Cluster, "constrained-mean-shift");
  ASSERT_NE(ms, nullptr);
  for (const char* key : {"bandwidth", "neighbourhood_radius", "max_iterations", "tolerance", "merge_radius"}) {
    EXPECT_NE(ms->schema.find(key), nullptr) << key;
  }
  const StageInfo* gmm = host().find_stage(StageKind::Cluster, "gmm");
  ASSERT_NE(gmm, nullptr);
  for (const char* key : {"components", "min_components", "max_components", "covariance", "regularization",
                          "max_iterations", "tolerance", "initializations"}) {
    EXPECT_NE(gmm->schema.find(key), nullptr) << key;
  }
}

TEST(ClustererPlugins, invalid_parameters_fail_at_creation) {
  EXPECT_THROW(make("gmm", {{"min_components", 5}, {"max_components", 2}}), PluginError);
  EXPECT_THROW(make("gmm", {{"covariance", "spherical"}}), PluginError);
  EXPECT_THROW(make("constrained-mean-shift", {{"bandwidth", -1.0}}), PluginError);
}

TEST(ClustererPlugins, gmm_with_fixed_order_and_full_covariance) {
  const Fixture& f = fixture();
  StageContext context;
  context.seed = 5;
  const Clustering c = make("gmm", {{"components", 4}, {"covariance", "full"}})->cluster(f.input, context);
  expect_valid(c, f.input);
  EXPECT_LE(c.cluster_count, 4);
  EXPECT_GE(c.cluster_count, 2);
}

}  // namespace
}  // namespace cohandle

namespace cohandle {
namespace {

TEST(ClustererPlugins, separate_orientations_and_treads_on_generated_cars) {
  // Generated cars with every part abstracted by its bounding box and the wheels by cylinders:
  // with default parameters no cluster mixes faces of different orientations (their n differ
  // by at least sqrt(2)) or wheel caps with treads, and all treads form one cluster.
  GenerateOptions options;
  options.count = 6;
  options.seed = 4;
  options.threads = 2;
  const Collection collection = generate_collection(options);
  Segmentation segmentation;
  const std::vector<Abstraction> abstractions = test::part_box_abstractions(collection, &segmentation);
  const ClusteringInput input = prepare_clustering(collection, segmentation, abstractions, SeedOptions(), 2);
  for (const char* name : {"constrained-mean-shift", "gmm"}) {
    StageContext context;
    context.threads = 2;
    const Clustering c = make(name)->cluster(input, context);
    expect_valid(c, input);
    std::map<int, std::string> orientation;
    std::set<int> treads;
    for (std::size_t i = 0; i < c.cluster.size(); ++i) {
      const std::string& surface = test::surface_name(abstractions, input.surfaces[i]);
      const std::string tag = surface.substr(surface.rfind(':') + 1);
      if (tag == "radial") treads.insert(c.cluster[i]);
      auto [it, inserted] = orientation.emplace(c.cluster[i], tag);
      EXPECT_EQ(it->second, tag) << name << ": " << surface << " in cluster " << c.cluster[i];
    }
    // One cluster of treads per wheel: front/back and left/right differ in position.
    if (std::string(name) == "constrained-mean-shift") {
      EXPECT_EQ(treads.size(), 4u) << name;
    }
    EXPECT_GE(c.cluster_count, 7) << name;
  }
}

}  // namespace
}  // namespace cohandle
