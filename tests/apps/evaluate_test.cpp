// cohandle evaluate: the Chamfer distance it scores with, and a small evaluation end to end.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cohandle/error.h"
#include "cohandle/evaluate/evaluate_edits.h"
#include "cohandle/io/mesh_io.h"
#include "support/test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;
using namespace cohandle;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

// A 1 x 1 square in the plane z = `z`, as two triangles.
Mesh square(double z) {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, z, 1, 0, z, 1, 1, z, 0, 1, z;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 2, 3;
  return m;
}

}  // namespace

TEST(Evaluate, the_chamfer_distance_is_zero_for_one_surface_and_the_offset_for_a_moved_one) {
  EXPECT_NEAR(symmetric_chamfer(square(0), square(0), 500, 1), 0.0, 1e-12);
  // Retessellated, the same surface is still at distance 0.
  Mesh split = square(0);
  split.V.conservativeResize(5, 3);
  split.V.row(4) << 0.5, 0.5, 0;
  split.F.resize(4, 3);
  split.F << 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4;
  EXPECT_NEAR(symmetric_chamfer(split, square(0), 500, 2), 0.0, 1e-12);
  // Every point of either square is 0.1 from the other: 0.1 over the diagonal sqrt(2).
  EXPECT_NEAR(symmetric_chamfer(square(0.1), square(0), 500, 3), 0.1 / std::sqrt(2.0), 1e-12);
  EXPECT_THROW(symmetric_chamfer(Mesh{}, square(0), 10, 1), InputError);
  EXPECT_THROW(evaluation_edits("airplanes"), InputError);
  EXPECT_EQ(evaluation_edits("cars").at(0).parameter, "wheel_radius");
}

// The propagation's accuracy on eight generated cars: every propagated wheel edit is closer to
// the generator's rebuild than the edited wheel alone, and on average at most half as far
// (docs/applications.md, "Accuracy against ground truth"; the bench measures twenty).
TEST(Evaluate, propagated_edits_are_closer_to_the_rebuild_than_the_edited_handle_alone) {
  TempDir dir;
  const std::string pipeline = std::string(COHANDLE_SOURCE_DIR) + "/pipelines/evaluate-cars.yaml";
  auto r = run_cohandle("evaluate --quiet --threads 2 --set collection.count=8 --out '" + (dir / "eval") + "' '" + pipeline + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json e = nlohmann::json::parse(read_file((dir.path() / "eval" / "evaluate.json").string()));
  ASSERT_EQ(e["edits"].size(), 8u);
  for (const auto& x : e["edits"]) {
    EXPECT_LT(x["chamfer_to_truth"].get<double>(), x["chamfer_no_propagation"].get<double>()) << x["shape"];
    // The rebuild it was scored against is kept beside the edit, vertex for vertex like the model.
    const fs::path folder = dir.path() / "eval" / "edits" / (std::to_string(x["task"].get<int>()) + "-" + x["shape"].get<std::string>());
    const Mesh truth = read_mesh((folder / "truth.obj").string());
    EXPECT_EQ(truth.V.rows(), read_mesh((folder / "original.obj").string()).V.rows());
  }
  EXPECT_LE(e["metrics"]["edit.chamfer_to_truth.cars"].get<double>(),
            0.5 * e["metrics"]["edit.chamfer_no_propagation.cars"].get<double>());
  // Style transfer toward the same cars with bigger wheels: keeping each car's standing brings
  // it closer to its big-wheeled self than it was, on average; drawing every DOF to the target's
  // most likely values (YK14 Eq. 6 as written) does not.
  ASSERT_EQ(e["style_transfer"].size(), 8u);
  ASSERT_EQ(e["style_transfer_likelihood"].size(), 8u);
  const double styled = e["metrics"]["edit.style_transfer.chamfer_to_truth.cars"].get<double>();
  const double unstyled = e["metrics"]["edit.style_transfer.chamfer_unedited.cars"].get<double>();
  EXPECT_LT(styled, unstyled);
  EXPECT_LT(styled, e["metrics"]["edit.style_transfer.likelihood.chamfer_to_truth.cars"].get<double>());
  for (const auto& x : e["style_transfer"]) {
    const fs::path folder = dir.path() / "eval" / "edits" / (std::to_string(x["task"].get<int>()) + "-" + x["shape"].get<std::string>());
    EXPECT_TRUE(fs::exists(folder / "truth.obj")) << folder;
    const nlohmann::json summary = nlohmann::json::parse(read_file((folder / "style_transfer.json").string()));
    EXPECT_EQ(summary["transfer"], "standing");
  }
  // The target collection was learned beside the run, from the same cars with bigger wheels.
  const std::string resolved = read_file((dir.path() / "eval-style-target" / "resolved.yaml").string());
  EXPECT_NE(resolved.find("wheel_radius"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("mean: 0.4"), std::string::npos) << resolved;
}

TEST(Evaluate, a_small_evaluation_scores_every_model_with_and_without_propagation) {
  TempDir dir;
  const std::string pipeline = std::string(COHANDLE_SOURCE_DIR) + "/pipelines/evaluate-cars.yaml";
  auto r = run_cohandle("evaluate --quiet --threads 2 --set collection.count=4 --out '" + (dir / "eval") + "' '" + pipeline + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("edit.chamfer_to_truth.cars="), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("edit.chamfer_no_propagation.cars="), std::string::npos) << r.out;
  const nlohmann::json e = nlohmann::json::parse(read_file((dir.path() / "eval" / "evaluate.json").string()));
  EXPECT_EQ(e["family"], "cars");
  ASSERT_EQ(e["edits"].size(), 4u);
  for (const auto& x : e["edits"]) {
    EXPECT_GT(x["chamfer_to_truth"].get<double>(), 0.0);
    EXPECT_GT(x["chamfer_no_propagation"].get<double>(), 0.0);
    EXPECT_LT(x["chamfer_to_truth"].get<double>(), 0.1);
    // The baseline moved the wheel only: its plan says so.
    const fs::path folder =
        dir.path() / "eval" / "edits" / (std::to_string(x["baseline_task"].get<int>()) + "-" + x["shape"].get<std::string>());
    const nlohmann::json plan = nlohmann::json::parse(read_file((folder / "edit_plan.json").string()));
    EXPECT_EQ(plan["status"], "not-propagated");
    for (const auto& h : plan["handles"]) {
      if (h["role"] != "user-edited") {
        EXPECT_EQ(h["values"], h["before"]) << h["name"];
      }
    }
  }
  EXPECT_EQ(e["metrics"]["edit.count.cars"], 4);
  // The co-deformation from the first model reaches every model, each scored.
  ASSERT_EQ(e["co_deform"].size(), 4u);
  for (const auto& x : e["co_deform"]) EXPECT_GT(x["chamfer_to_truth"].get<double>(), 0.0);
  EXPECT_NE(r.out.find("edit.co_deform.chamfer_to_truth.cars="), std::string::npos) << r.out;
  // A folder collection has no ground truth to score against.
  write_file(dir / "p.yaml", "version: 1\ncollection: { path: . }\nstages:\n  segment: { plugin: given-labels }\n");
  auto bad = run_cohandle("evaluate --quiet p.yaml", dir.path().string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("the collection must be generated"), std::string::npos) << bad.err;
}
