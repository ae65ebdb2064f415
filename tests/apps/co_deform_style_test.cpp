// Co-deformation (YK14 Fig. 17) and style transfer (YK14 Eq. 6, Fig. 18) tasks, end to end:
// what they write, the reported skips, and the errors for sources and targets that do not fit.
#include <filesystem>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace fs = std::filesystem;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

// Five generated models of `family` through the shipped analysis stages and lp; `deform` adds
// the influence deformer.
std::string pipeline(const std::string& tasks, const std::string& family = "cars", int seed = 1, bool deform = false,
                     const std::string& constraints = "on") {
  return "version: 1\n"
         "name: apps-test\n"
         "collection: { generate: " + family + ", count: 5, seed: " + std::to_string(seed) + " }\n"
         "stages:\n"
         "  segment: { plugin: given-labels }\n"
         "  abstract: { plugin: primitive-fit }\n"
         "  cluster: { plugin: constrained-mean-shift }\n"
         "  propagate: { plugin: lp }\n" +
         "  propagation: { constraints: " + constraints + " }\n" + (deform ? "  deform: { plugin: influence }\n" : "") +
         "output: { segments: false }\n" + (tasks.empty() ? "" : "tasks:\n" + tasks);
}

struct RunResult {
  cohandle::test::CommandResult result;
  fs::path out;
};

RunResult run(const TempDir& dir, const std::string& yaml, const std::string& out = "out", const std::string& file = "p.yaml") {
  write_file(dir / file, yaml);
  RunResult r;
  r.out = dir.path() / out;
  r.result = run_cohandle("run --threads 2 --out '" + r.out.string() + "' " + file, dir.path().string());
  return r;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p.string())); }

}  // namespace

TEST(CoDeform, an_edit_is_carried_to_every_model_of_the_collection) {
  TempDir dir;
  RunResult r = run(dir, pipeline("  - co-deform: { shape: car-03, handle: \"wheel-front-left:radial\", set: { r: \"+20%\" } }\n",
                                  "cars", 1, true));
  ASSERT_EQ(r.result.exit_code, 0) << r.result.err;
  const nlohmann::json summary = read_json(r.out / "edits" / "0-car-03" / "co_deform.json");
  EXPECT_EQ(summary["source"], "car-03");
  // The source first, then the others in collection order.
  EXPECT_EQ(summary["models"], (nlohmann::json{"car-03", "car-00", "car-01", "car-02", "car-04"}));
  EXPECT_TRUE(summary["skipped"].empty());
  for (const std::string id : {"car-00", "car-01", "car-02", "car-03", "car-04"}) {
    const fs::path folder = r.out / "edits" / ("0-" + id);
    const nlohmann::json plan = read_json(folder / "edit_plan.json");
    EXPECT_EQ(plan["kind"], "co-deform");
    EXPECT_EQ(plan["shape_id"], id);
    ASSERT_EQ(plan["user_values"].size(), 1u) << id;
    // The relative value applies to each model's own wheel.
    EXPECT_NEAR(plan["user_values"][0]["value"].get<double>(), 1.2 * plan["user_values"][0]["before"].get<double>(), 1e-12);
    EXPECT_TRUE(fs::exists(folder / "deformed.obj")) << id;
    EXPECT_TRUE(fs::exists(folder / "handles.obj")) << id;
    EXPECT_TRUE(fs::exists(folder / "deformed.glb")) << id;
    const nlohmann::json figures = read_json(folder / "deform.json");
    EXPECT_TRUE(figures.contains("contact_gap_change")) << id;
    EXPECT_GE(figures["symmetry_error_before"].get<double>(), 0.0) << id;
    EXPECT_TRUE(figures.contains("symmetry_change")) << id;
  }
  const nlohmann::json metrics = read_json(r.out / "results.json")["metrics"];
  EXPECT_EQ(metrics["co_deform.models"], 5);
  EXPECT_EQ(metrics["co_deform.skipped"], 0);
  EXPECT_EQ(metrics["propagate.plans"], 5);
  EXPECT_EQ(metrics["deform.edits"], 5);
  EXPECT_TRUE(metrics.contains("deform.symmetry_change"));
}

TEST(CoDeform, models_without_the_handle_are_skipped_and_reported) {
  TempDir dir;
  // Only some generated cars carry a roof box (has_roof_box): find one that does.
  RunResult learn = run(dir, pipeline(""), "learn");
  ASSERT_EQ(learn.result.exit_code, 0) << learn.result.err;
  const nlohmann::json handles = read_json(learn.out / "handles.json");
  std::string roof_box, with;
  std::set<std::string> carriers;
  for (const auto& h : handles["handles"]) {
    if (h["name"].get<std::string>().rfind("roof-box:", 0) != 0) continue;
    roof_box = h["name"];
    for (const auto& i : h["instances"]) carriers.insert(i["shape_id"].get<std::string>());
    break;
  }
  if (roof_box.empty() || carriers.size() == 5) GTEST_SKIP() << "every or no model of the collection has a roof box";
  with = *carriers.begin();
  RunResult r = run(dir, pipeline("  - co-deform: { shape: " + with + ", handle: \"" + roof_box + "\", set: { sx: \"+10%\" } }\n", "cars", 1, false, "off"));
  ASSERT_EQ(r.result.exit_code, 0) << r.result.err;
  const nlohmann::json summary = read_json(r.out / "edits" / ("0-" + with) / "co_deform.json");
  EXPECT_EQ(summary["models"].size(), carriers.size());
  EXPECT_EQ(summary["skipped"].size(), 5 - carriers.size());
  for (const auto& skip : summary["skipped"]) {
    EXPECT_EQ(carriers.count(skip["shape"].get<std::string>()), 0u);
    EXPECT_NE(skip["reason"].get<std::string>().find("is not on model"), std::string::npos) << skip.dump();
    EXPECT_FALSE(fs::exists(r.out / "edits" / ("0-" + skip["shape"].get<std::string>())));
  }
  const nlohmann::json results = read_json(r.out / "results.json");
  EXPECT_EQ(results["metrics"]["co_deform.skipped"], 5 - carriers.size());
  EXPECT_NE(results["notes"].dump().find("(co-deform): model '"), std::string::npos) << results["notes"].dump();
  EXPECT_NE(r.result.err.find("note: tasks[0] (co-deform): model '"), std::string::npos) << r.result.err;
}

TEST(CoDeform, a_source_outside_the_collection_is_an_error) {
  TempDir dir;
  RunResult r = run(dir, pipeline("  - co-deform: { shape: car-77, handle: \"wheel-front-left:radial\", set: { r: \"+20%\" } }\n"));
  EXPECT_EQ(r.result.exit_code, 2);
  EXPECT_NE(r.result.err.find("p.yaml:12:16: error: tasks[0] (co-deform on 'car-77'): model 'car-77' is not in the collection"),
            std::string::npos)
      << r.result.err;
  EXPECT_FALSE(fs::exists(r.out));
}

TEST(StyleTransfer, a_model_takes_the_statistics_of_another_collection) {
  TempDir dir;
  RunResult other = run(dir, pipeline("", "cars", 7), "other");
  ASSERT_EQ(other.result.exit_code, 0) << other.result.err;
  RunResult r = run(dir, pipeline("  - style-transfer: { shape: car-02, target: { run: other } }\n", "cars", 1, true));
  ASSERT_EQ(r.result.exit_code, 0) << r.result.err;
  const fs::path folder = r.out / "edits" / "0-car-02";
  const nlohmann::json plan = read_json(folder / "edit_plan.json");
  EXPECT_EQ(plan["kind"], "style-transfer");
  EXPECT_TRUE(plan["user_values"].empty());
  EXPECT_NE(plan["notes"].dump().find("statistics of the target collection"), std::string::npos) << plan["notes"].dump();
  const nlohmann::json style = read_json(folder / "style_transfer.json");
  EXPECT_EQ(style["target_run"], (dir.path() / "other").lexically_normal().string());
  EXPECT_EQ(style["target_category"], "cars");
  EXPECT_GT(style["matched_handles"].get<int>(), 0);
  EXPECT_TRUE(fs::exists(folder / "deformed.obj"));
  // The other collection's statistics drive the solve: the plan differs from the one against
  // the model's own collection (an alter with no values).
  RunResult own = run(dir, pipeline("  - alter: { shape: car-02 }\n", "cars", 1), "own", "own.yaml");
  ASSERT_EQ(own.result.exit_code, 0) << own.result.err;
  const nlohmann::json own_plan = read_json(own.out / "edits" / "0-car-02" / "edit_plan.json");
  ASSERT_EQ(own_plan["handles"].size(), plan["handles"].size());
  bool differs = false;
  for (std::size_t h = 0; h < plan["handles"].size(); ++h) differs = differs || plan["handles"][h]["values"] != own_plan["handles"][h]["values"];
  EXPECT_TRUE(differs);
  EXPECT_EQ(read_json(r.out / "results.json")["metrics"]["style_transfer.tasks"], 1);
}

TEST(StyleTransfer, a_target_of_another_category_or_no_run_is_an_error) {
  TempDir dir;
  RunResult planes = run(dir, pipeline("", "airplanes", 1), "planes");
  ASSERT_EQ(planes.result.exit_code, 0) << planes.result.err;
  RunResult r = run(dir, pipeline("  - style-transfer: { shape: car-02, target: { run: planes } }\n"));
  EXPECT_EQ(r.result.exit_code, 2);
  EXPECT_NE(r.result.err.find("p.yaml:12:21: error: tasks[0] (style-transfer on 'car-02'): target run"), std::string::npos)
      << r.result.err;
  EXPECT_NE(r.result.err.find("no handle of the target collection (category 'airplanes'"), std::string::npos) << r.result.err;
  EXPECT_FALSE(fs::exists(r.out));
  RunResult missing = run(dir, pipeline("  - style-transfer: { shape: car-02, target: { run: nowhere } }\n"));
  EXPECT_EQ(missing.result.exit_code, 2);
  EXPECT_NE(missing.result.err.find("no handles.json in the target run"), std::string::npos) << missing.result.err;
  write_file(dir / "a.yaml", pipeline("  - alter: { shape: car-02, propagate: false }\n  - edit: { shape: car-02, handle: \"body:+x\", "
                                      "set: { sx: 0.3 }, propagate: 1 }\n"));
  auto a = run_cohandle("validate a.yaml", dir.path().string());
  EXPECT_EQ(a.exit_code, 2);
  EXPECT_NE(a.err.find("tasks[0].alter.propagate: only 'edit' and 'co-deform' tasks may leave out the propagation"),
            std::string::npos)
      << a.err;
  EXPECT_NE(a.err.find("tasks[1].edit.propagate: expected true or false, got 1"), std::string::npos) << a.err;
  write_file(dir / "v.yaml", pipeline("  - style-transfer: { shape: car-02, target: { rn: x } }\n"));
  auto v = run_cohandle("validate v.yaml", dir.path().string());
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.err.find("tasks[0].style-transfer.target.rn: unknown key (did you mean 'run'?)"), std::string::npos) << v.err;
}
