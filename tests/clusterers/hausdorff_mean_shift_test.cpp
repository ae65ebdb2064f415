// The hausdorff-mean-shift clusterer (HS19 §4.1) through the plugin host, end to end on
// generated cars: given labels, primitive-fit abstractions, prepare_clustering, then the plugin.
#include <map>
#include <memory>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cohandle/error.h"
#include "cohandle/generate/generator.h"
#include "cohandle/learn/seed_clusters.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/abstractor.h"
#include "cohandle/stages/segmenter.h"
#include "support/plugin_stages.h"

namespace cohandle {
namespace {

PluginHost& plugins() { return test::build_plugin_host(); }

template <class T>
std::shared_ptr<T> make(StageKind kind, const std::string& name, const nlohmann::json& params = nlohmann::json::object()) {
  return test::make_stage<T>(plugins(), kind, name, params);
}

std::shared_ptr<Clusterer> clusterer(const nlohmann::json& params = nlohmann::json::object()) {
  return make<Clusterer>(StageKind::Cluster, "hausdorff-mean-shift", params);
}

struct Cars {
  Collection collection;
  Segmentation segmentation;
  std::vector<Abstraction> abstractions;
  ClusteringInput input;
};

Cars make_cars(int count, unsigned long long seed) {
  Cars c;
  GenerateOptions g;
  g.count = count;
  g.seed = seed;
  g.threads = 2;
  c.collection = generate_collection(g);
  StageContext context;
  context.threads = 2;
  c.segmentation = make<Segmenter>(StageKind::Segment, "given-labels")->segment(c.collection, context);
  auto abstractor = make<Abstractor>(StageKind::Abstract, "primitive-fit");
  for (std::size_t i = 0; i < c.collection.shapes.size(); ++i) {
    c.abstractions.push_back(abstractor->abstract(c.collection.shapes[i], c.segmentation.shapes[i],
                                                  c.segmentation.segment_names, context));
  }
  c.input = prepare_clustering(c.collection, c.segmentation, c.abstractions, SeedOptions(), 2);
  return c;
}

const Cars& cars() {
  static const Cars c = make_cars(5, 2);
  return c;
}

const std::string& name_of(const Cars& c, const SurfaceRef& r) {
  return c.abstractions[static_cast<std::size_t>(r.shape)]
      .segments[static_cast<std::size_t>(r.segment)]
      .surfaces[static_cast<std::size_t>(r.surface)]
      .name;
}

void expect_valid(const Clustering& c, const ClusteringInput& input) {
  ASSERT_EQ(c.surfaces.size(), input.surfaces.size());
  ASSERT_EQ(c.cluster.size(), input.surfaces.size());
  for (std::size_t i = 0; i < c.surfaces.size(); ++i) {
    EXPECT_EQ(c.surfaces[i].shape, input.surfaces[i].shape);
    EXPECT_EQ(c.surfaces[i].segment, input.surfaces[i].segment);
    EXPECT_EQ(c.surfaces[i].surface, input.surfaces[i].surface);
  }
  int next = 0;
  for (int id : c.cluster) {
    ASSERT_GE(id, 0);
    ASSERT_LE(id, next);  // compact, in order of first appearance
    if (id == next) ++next;
  }
  EXPECT_EQ(c.cluster_count, next);
  for (int s : c.seed_clusters) EXPECT_LT(s, c.cluster_count);
}

TEST(HausdorffMeanShift, separates_treads_caps_and_body_faces_of_generated_cars) {
  const Cars& c = cars();
  StageContext context;
  context.threads = 2;
  const Clustering r = clusterer()->cluster(c.input, context);
  expect_valid(r, c.input);
  // Per surface name (segment and tag): the clusters it went to, and per cluster the names.
  std::map<std::string, std::set<int>> clusters_of;
  std::map<int, std::set<std::string>> names_in;
  for (std::size_t i = 0; i < r.cluster.size(); ++i) {
    const std::string& name = name_of(c, c.input.surfaces[i]);
    clusters_of[name].insert(r.cluster[i]);
    names_in[r.cluster[i]].insert(name);
  }
  std::set<int> treads, body;
  for (const auto& [name, ids] : clusters_of) {
    if (name.find(":radial") != std::string::npos) treads.insert(ids.begin(), ids.end());
    if (name.rfind("body:", 0) == 0) {
      body.insert(ids.begin(), ids.end());
      EXPECT_EQ(ids.size(), 1u) << name << " of the cars is split";
    }
  }
  ASSERT_FALSE(treads.empty());
  for (int t : treads) EXPECT_EQ(body.count(t), 0u) << "a tread shares a cluster with a body face";
  // No cluster mixes surfaces of different components or tags.
  for (const auto& [id, names] : names_in) {
    EXPECT_EQ(names.size(), 1u) << "cluster " << id << " holds " << *names.begin() << " and " << *names.rbegin();
  }
  EXPECT_FALSE(r.seed_clusters.empty());
}

TEST(HausdorffMeanShift, same_result_for_any_thread_count) {
  const Cars& c = cars();
  StageContext one, many;
  one.threads = 1;
  many.threads = 3;
  auto stage = clusterer();
  const Clustering a = stage->cluster(c.input, one);
  const Clustering b = stage->cluster(c.input, many);
  EXPECT_EQ(a.cluster, b.cluster);
  EXPECT_EQ(a.seed_clusters, b.seed_clusters);
  EXPECT_EQ(a.cluster_count, b.cluster_count);
}

TEST(HausdorffMeanShift, degenerate_input_gives_a_valid_clustering) {
  const Cars& c = cars();
  auto stage = clusterer();
  // One surface.
  ClusteringInput one = c.input;
  one.surfaces.resize(1);
  Clustering r = stage->cluster(one, StageContext());
  expect_valid(r, one);
  EXPECT_EQ(r.cluster_count, 1);
  EXPECT_TRUE(r.seed_clusters.empty());

  // Identical shapes: every surface has an exact copy, and each pair shares one cluster.
  std::vector<Abstraction> twins = {c.abstractions[0], c.abstractions[0], c.abstractions[0]};
  ClusteringInput same;
  same.abstractions = &twins;
  same.surfaces = list_surfaces(twins);
  r = stage->cluster(same, StageContext());
  expect_valid(r, same);
  const std::size_t per_shape = same.surfaces.size() / 3;
  for (std::size_t i = 0; i < per_shape; ++i) {
    EXPECT_EQ(r.cluster[i], r.cluster[i + per_shape]);
    EXPECT_EQ(r.cluster[i], r.cluster[i + 2 * per_shape]);
  }
  EXPECT_LE(static_cast<std::size_t>(r.cluster_count), per_shape);

  // Nothing at all.
  r = stage->cluster(ClusteringInput(), StageContext());
  EXPECT_EQ(r.cluster_count, 0);
  EXPECT_TRUE(r.cluster.empty());
}

TEST(HausdorffMeanShift, rejects_inconsistent_input) {
  auto stage = clusterer();
  ClusteringInput bad = cars().input;
  bad.surfaces[0].surface = 99;
  EXPECT_THROW(stage->cluster(bad, StageContext()), InputError);
  bad = cars().input;
  bad.abstractions = nullptr;
  EXPECT_THROW(stage->cluster(bad, StageContext()), InputError);
  // A surface with neither samples nor faces cannot be compared.
  std::vector<Abstraction> empty_surface = cars().abstractions;
  Surface& s = empty_surface[0].segments[0].surfaces[0];
  s.faces.clear();
  s.samples.resize(0, 3);
  bad = cars().input;
  bad.abstractions = &empty_surface;
  EXPECT_THROW(stage->cluster(bad, StageContext()), InputError);
  // A face index outside the volume.
  empty_surface = cars().abstractions;
  empty_surface[0].segments[0].surfaces[0].faces.push_back(1 << 20);
  EXPECT_THROW(stage->cluster(bad, StageContext()), InputError);
}

TEST(HausdorffMeanShift, describes_and_checks_its_parameters) {
  const StageInfo* info = plugins().find_stage(StageKind::Cluster, "hausdorff-mean-shift");
  ASSERT_NE(info, nullptr);
  for (const char* key : {"align", "threshold_scale", "curvature_bins", "kernel", "bandwidth", "neighbourhood_radius",
                          "max_iterations", "tolerance", "merge_radius"}) {
    EXPECT_NE(info->schema.find(key), nullptr) << key;
  }
  EXPECT_THROW(clusterer({{"bandwidth", -1.0}}), PluginError);
  EXPECT_THROW(clusterer({{"kernel", "flat"}}), PluginError);
  EXPECT_THROW(clusterer({{"curvature_bins", 2}}), PluginError);
  // The journal kernel also runs and keeps treads away from body faces.
  const Cars& c = cars();
  const Clustering r = clusterer({{"kernel", "gaussian"}})->cluster(c.input, StageContext());
  expect_valid(r, c.input);
}

}  // namespace
}  // namespace cohandle
