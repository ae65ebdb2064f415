// cohandle run with a deform stage: every edit plan is applied to its model's original mesh.
#include <array>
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

INSTANTIATE_TEST_SUITE_P(Deformers, PipelineDeform, ::testing::Values("fem", "arap", "influence"));
