// Degenerate collections through the whole analysis: clear errors or documented fallbacks,
// never NaN in handles.json.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace fs = std::filesystem;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

const char* kStages =
    "stages:\n  segment: { plugin: given-labels }\n  abstract: { plugin: primitive-fit }\n"
    "  cluster: { plugin: constrained-mean-shift }\noutput: { segments: false }\n";

// An axis-aligned box as OBJ text under group `label`, vertex indices offset by `base`.
std::string box_obj(const std::string& label, double x0, double y0, double z0, double dx, double dy, double dz,
                    int base) {
  std::string text;
  for (int i = 0; i < 8; ++i) {
    text += "v " + std::to_string(x0 + (i & 1 ? dx : 0)) + " " + std::to_string(y0 + (i & 2 ? dy : 0)) + " " +
            std::to_string(z0 + (i & 4 ? dz : 0)) + "\n";
  }
  text += "g " + label + "\n";
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    text += "f " + std::to_string(base + q[0] + 1) + " " + std::to_string(base + q[1] + 1) + " " +
            std::to_string(base + q[2] + 1) + " " + std::to_string(base + q[3] + 1) + "\n";
  }
  return text;
}

void expect_finite_json(const std::string& text) {
  EXPECT_EQ(text.find("null"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
}

}  // namespace

TEST(DegenerateCollection, one_model_runs_with_finite_statistics) {
  TempDir dir;
  write_file(dir / "p.yaml", std::string("version: 1\ncollection: { generate: cars, count: 1 }\n") + kStages);
  auto r = run_cohandle("run '" + (dir / "p.yaml") + "' --quiet --out '" + (dir / "out") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string handles = read_file(dir / "out/handles.json");
  expect_finite_json(handles);
  EXPECT_FALSE(nlohmann::json::parse(handles)["handles"].empty());
}

TEST(DegenerateCollection, identical_models_and_a_segment_in_one_model_only) {
  TempDir dir;
  // Three identical models (zero variance everywhere); the last one also has a "roof" segment.
  for (int m = 0; m < 3; ++m) {
    std::string obj = box_obj("body", 0, 0, 0, 4, 1, 2, 0) + box_obj("wheel", 0.5, -0.3, -0.2, 0.6, 0.6, 0.2, 8);
    if (m == 2) obj += box_obj("roof", 1, 1, 0.5, 2, 0.3, 1, 16);
    write_file(dir / ("models/m" + std::to_string(m) + ".obj"), obj);
  }
  write_file(dir / "p.yaml", std::string("version: 1\ncollection: { path: models }\n") + kStages);
  auto r = run_cohandle("run '" + (dir / "p.yaml") + "' --quiet --out '" + (dir / "out") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string handles = read_file(dir / "out/handles.json");
  expect_finite_json(handles);
  EXPECT_FALSE(nlohmann::json::parse(handles)["handles"].empty());
  // The segment only one model has is abstracted and clustered like the others.
  EXPECT_NE(read_file(dir / "out/abstractions/m2.obj").find("g roof:"), std::string::npos);
  EXPECT_EQ(read_file(dir / "out/abstractions/m1.obj").find("g roof:"), std::string::npos);
}

TEST(DegenerateCollection, zero_area_segment_is_a_clear_error) {
  TempDir dir;
  std::string obj = box_obj("body", 0, 0, 0, 4, 1, 2, 0);
  obj += "v 5 5 5\nv 5 5 5\nv 5 5 5\ng sliver\nf 9 10 11\n";
  write_file(dir / "models/a.obj", obj);
  write_file(dir / "models/b.obj", obj);
  write_file(dir / "p.yaml", std::string("version: 1\ncollection: { path: models }\n") + kStages);
  auto r = run_cohandle("run '" + (dir / "p.yaml") + "' --quiet --out '" + (dir / "out") + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("sliver"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}
