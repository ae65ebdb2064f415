// cohandle run with a deform stage: every edit plan is applied to its model's original mesh.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

using namespace cohandle::test;

namespace {

std::vector<std::array<double, 3>> obj_vertices(const std::string& path) {
  std::vector<std::array<double, 3>> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream s(line.substr(2));
    std::array<double, 3> v{};
    s >> v[0] >> v[1] >> v[2];
    out.push_back(v);
  }
  return out;
}

std::string pipeline(const std::string& deformer) {
  return "version: 1\nname: deform-task\nseed: 1\n"
         "collection: { generate: cars, count: 6, seed: 2 }\n"
         "stages:\n"
         "  segment: { plugin: given-labels }\n"
         "  abstract: { plugin: primitive-fit }\n"
         "  cluster: { plugin: constrained-mean-shift }\n"
         "  propagate: { plugin: sqp }\n"
         "  deform: { plugin: " + deformer + " }\n"
         "tasks:\n"
         "  - edit: { shape: car-02, handle: \"wheel-front-left:radial\", set: { r: \"+20%\" } }\n"
         "output: { segments: false }\n";
}

}  // namespace

class PipelineDeform : public ::testing::TestWithParam<std::string> {};

TEST_P(PipelineDeform, an_edit_writes_the_deformed_model_and_its_figures) {
  TempDir dir;
  write_file(dir / "p.yaml", pipeline(GetParam()));
  ASSERT_EQ(run_cohandle("generate cars --count 6 --seed 2 --out gen", dir.path().string()).exit_code, 0);
  const CommandResult r = run_cohandle("run p.yaml --quiet --out out", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto deformed = obj_vertices(dir / "out/edits/0-car-02/deformed.obj");
  const auto original = obj_vertices(dir / "gen/car-02.obj");
  ASSERT_EQ(deformed.size(), original.size());
  ASSERT_FALSE(deformed.empty());
  double largest = 0.0;
  for (std::size_t i = 0; i < deformed.size(); ++i) {
    double d = 0.0;
    for (int k = 0; k < 3; ++k) d += (deformed[i][k] - original[i][k]) * (deformed[i][k] - original[i][k]);
    ASSERT_TRUE(std::isfinite(d));
    largest = std::max(largest, std::sqrt(d));
  }
  // A 20 % larger front wheel (radius about 0.33 m) moves its rim by several centimetres, and
  // nothing flies away.
  EXPECT_GT(largest, 0.02);
  EXPECT_LT(largest, 1.0);
  const nlohmann::json results = nlohmann::json::parse(read_file(dir / "out/results.json"));
  const nlohmann::json& m = results.at("metrics");
  EXPECT_EQ(m.at("deform.edits"), 1);
  for (const char* key : {"deform.seconds_median", "deform.precompute_seconds", "deform.handle_residual",
                          "deform.volume_change", "deform.salient_distortion", "deform.inverted_tets"}) {
    EXPECT_TRUE(m.contains(key)) << key;
  }
  const nlohmann::json figures = nlohmann::json::parse(read_file(dir / "out/edits/0-car-02/deform.json"));
  EXPECT_FALSE(figures.contains("V"));
  EXPECT_EQ(figures.at("shape_id").get<std::string>().empty(), false);
}

// A free-form edit: the body's top (body:+y), seen from the side, tilted by a silhouette that
// keeps its rear (u = 0) and raises its front (u = 1) by 0.05 of its length. The handle is
// user-edited in the plan, the plan records the silhouette, the front of the body's top rises,
// and the contact-gap figure is written.
TEST_P(PipelineDeform, a_silhouette_edit_reshapes_the_handle_surface) {
  TempDir dir;
  std::string yaml = pipeline(GetParam());
  const std::string edit = "  - edit: { shape: car-02, handle: \"wheel-front-left:radial\", set: { r: \"+20%\" } }\n";
  yaml.replace(yaml.find(edit), edit.size(),
               "  - edit: { shape: car-02, handle: \"body:+y\", silhouette: { view: side, points: [[0, 0], [1, 0.05]] } }\n");
  write_file(dir / "p.yaml", yaml);
  ASSERT_EQ(run_cohandle("generate cars --count 6 --seed 2 --out gen", dir.path().string()).exit_code, 0);
  const CommandResult r = run_cohandle("run p.yaml --quiet --out out", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json plan = nlohmann::json::parse(read_file(dir / "out/edits/0-car-02/edit_plan.json"));
  ASSERT_EQ(plan.at("silhouettes").size(), 1u);
  EXPECT_EQ(plan.at("silhouettes")[0].at("handle_name"), "body:+y");
  EXPECT_EQ(plan.at("silhouettes")[0].at("silhouette").at("view"), "side");
  bool user_edited = false;
  for (const auto& h : plan.at("handles")) {
    if (h.at("name") == "body:+y") user_edited = h.at("role") == "user-edited";
  }
  EXPECT_TRUE(user_edited);
  // The file frame keeps the generator's axes (y up, z forward). The body's top (its vertices
  // within 0.01 of the model's highest point: the cabin roof, over a part of the box's length)
  // tilts: every one of them rises, the front ones more, by about 0.05 per unit of z.
  const auto deformed = obj_vertices(dir / "out/edits/0-car-02/deformed.obj");
  const auto original = obj_vertices(dir / "gen/car-02.obj");
  ASSERT_EQ(deformed.size(), original.size());
  double y_max = -1e9;
  for (const auto& v : original) y_max = std::max(y_max, v[1]);
  std::size_t rear = 0, front = 0, top = 0;
  double lowest_rise = 1e9, largest = 0.0;
  for (std::size_t i = 0; i < deformed.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(std::isfinite(deformed[i][k]));
      largest = std::max(largest, std::abs(deformed[i][k] - original[i][k]));
    }
    if (original[i][1] < y_max - 0.01) continue;
    if (top++ == 0 || original[i][2] < original[rear][2]) rear = i;
    if (top == 1 || original[i][2] > original[front][2]) front = i;
    lowest_rise = std::min(lowest_rise, deformed[i][1] - original[i][1]);
  }
  ASSERT_GT(top, 10u);
  const double slope = ((deformed[front][1] - original[front][1]) - (deformed[rear][1] - original[rear][1])) /
                       (original[front][2] - original[rear][2]);
  EXPECT_GT(lowest_rise, 0.0);
  EXPECT_GT(slope, 0.03) << GetParam();
  EXPECT_LT(slope, 0.1) << GetParam();
  EXPECT_LT(largest, 1.0);
  std::printf("%s: body top tilted with slope %.4f (0.05 asked), lowest rise %.4f\n", GetParam().c_str(), slope, lowest_rise);
  const nlohmann::json figures = nlohmann::json::parse(read_file(dir / "out/edits/0-car-02/deform.json"));
  EXPECT_TRUE(figures.contains("contact_gap_change"));
  EXPECT_TRUE(figures.at("contact_pairs").is_array());
  const nlohmann::json results = nlohmann::json::parse(read_file(dir / "out/results.json"));
  EXPECT_EQ(results.at("metrics").at("deform.contact_gap_change").get<double>(),
            figures.at("contact_gap_change").get<double>());
}

INSTANTIATE_TEST_SUITE_P(Deformers, PipelineDeform, ::testing::Values("fem", "arap", "influence"));
