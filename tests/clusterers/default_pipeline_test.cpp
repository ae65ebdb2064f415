// The default YK14 pipeline end to end on generated cars: clusters match the generator's ground
// truth, and the four wheels' treads are four handles.
#include <map>
#include <set>
#include <vector>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace {

using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

TEST(DefaultPipeline, clusters_generated_cars_like_the_ground_truth) {
  TempDir dir;
  write_file(dir / "cars.yaml",
             "version: 1\nname: cars\nseed: 1\ncollection: { generate: cars, count: 8, seed: 1 }\n"
             "stages:\n  segment: { plugin: given-labels }\n  abstract: { plugin: primitive-fit }\n"
             "  cluster: { plugin: constrained-mean-shift }\noutput: { segments: false }\n");
  auto r = run_cohandle("run cars.yaml --quiet --threads 2 --out out", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const nlohmann::json results = nlohmann::json::parse(read_file(dir / "out/results.json"));
  const nlohmann::json& metrics = results.at("metrics");
  // 0.93 on these 8 cars (0.90-0.92 on 19 of seeds 1-3); h = 0.25 gives 0.2.
  EXPECT_GE(metrics.at("cluster.accuracy").get<double>(), 0.8) << metrics.dump(1);
  EXPECT_GE(metrics.at("cluster.ari").get<double>(), 0.75) << metrics.dump(1);
  EXPECT_GT(metrics.at("cluster.truth_coverage").get<double>(), 0.7) << metrics.dump(1);

  // Every wheel's radial surfaces form one cylinder handle of their own, so the learned
  // conditionals can relate, e.g., the front-left and the front-right wheel radii.
  const nlohmann::json segmentation = nlohmann::json::parse(read_file(dir / "out/segmentation.json"));
  const auto names = segmentation.at("segment_names").get<std::vector<std::string>>();
  // An instance's segment indexes the segments present in its shape, in increasing id order.
  std::vector<std::vector<int>> present;
  for (const auto& shape : segmentation.at("shapes")) {
    const auto labels = shape.at("face_segment").get<std::vector<int>>();
    const std::set<int> ids(labels.begin(), labels.end());
    present.emplace_back(ids.begin(), ids.end());
  }
  const nlohmann::json handles = nlohmann::json::parse(read_file(dir / "out/handles.json"));
  std::map<std::string, std::set<int>> tread_handles;  // wheel segment -> handles of its treads
  for (std::size_t h = 0; h < handles.at("handles").size(); ++h) {
    const nlohmann::json& handle = handles.at("handles")[h];
    const std::string name = handle.at("name").get<std::string>();
    if (name.size() < 7 || name.compare(name.size() - 7, 7, ":radial") != 0) continue;
    EXPECT_EQ(handle.at("family"), "cylinder") << name;
    for (const auto& instance : handle.at("instances")) {
      const auto& shape_segments = present.at(instance.at("shape").get<std::size_t>());
      const int segment = shape_segments.at(instance.at("segment").get<std::size_t>());
      tread_handles[names.at(static_cast<std::size_t>(segment))].insert(static_cast<int>(h));
    }
  }
  ASSERT_EQ(tread_handles.size(), 4u);  // the four wheels, and nothing else in tread handles
  std::set<int> distinct;
  for (const auto& [wheel, ids] : tread_handles) {
    EXPECT_EQ(ids.size(), 1u) << wheel;
    distinct.insert(ids.begin(), ids.end());
  }
  EXPECT_EQ(distinct.size(), 4u) << "front/back and left/right treads must be different handles";
}

}  // namespace
