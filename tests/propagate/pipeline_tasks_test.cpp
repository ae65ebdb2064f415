// Tasks in pipelines: validation with file:line:col, errors found after learning, and
// end-to-end runs of `cohandle run` with the test propagator writing edit plans and metrics.
#include <filesystem>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

const std::string kPluginPath = std::string("--plugin-path '") + COHANDLE_TEST_PLUGIN_DIR + "/propagator' ";

// Five generated cars through the shipped analysis stages, then `propagate_params` and `tasks`.
std::string pipeline(const std::string& tasks, const std::string& propagate_params = "{ mode: coordinate }",
                     const std::string& extra_stages = "") {
  return "version: 1\n"
         "name: edit-test\n"
         "collection: { generate: cars, count: 5, seed: 1 }\n"
         "stages:\n"
         "  segment: { plugin: given-labels }\n"
         "  abstract: { plugin: primitive-fit }\n"
         "  cluster: { plugin: constrained-mean-shift }\n"
         "  propagate: { plugin: test-propagator, params: " + propagate_params + " }\n" + extra_stages +
         "output: { segments: false }\n"
         "tasks:\n" + tasks;
}

struct RunResult {
  cohandle::test::CommandResult result;
  fs::path out;
};

RunResult run(const TempDir& dir, const std::string& yaml, bool quiet = true) {
  write_file(dir / "p.yaml", yaml);
  RunResult r;
  r.out = dir.path() / "out";
  r.result = run_cohandle(kPluginPath + "run " + (quiet ? "--quiet " : "") + "--threads 2 --out '" + r.out.string() + "' p.yaml",
                          dir.path().string());
  return r;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p.string())); }

const nlohmann::json* find_handle(const nlohmann::json& plan, const std::string& name) {
  for (const auto& h : plan["handles"]) {
    if (h["name"] == name) return &h;
  }
  return nullptr;
}

}  // namespace

TEST(PipelineTasks, an_edit_writes_its_plan_and_the_metrics) {
  TempDir dir;
  // The shipped lp solver: the anchor's radius and its spans are tied by identities, which the
  // fixture's coordinate-wise solver cannot move together.
  std::string yaml = pipeline("  - edit: { shape: car-03, handle: \"wheel-front-left:radial\", set: { r: \"+20%\" } }\n"
                              "  - alter: { shape: car-01 }\n");
  const std::string fixture = "plugin: test-propagator, params: { mode: coordinate }";
  ASSERT_NE(yaml.find(fixture), std::string::npos);
  yaml.replace(yaml.find(fixture), fixture.size(), "plugin: lp");
  RunResult r = run(dir, yaml);
  ASSERT_EQ(r.result.exit_code, 0) << r.result.err;
  const fs::path plan_file = r.out / "edits" / "0-car-03" / "edit_plan.json";
  ASSERT_TRUE(fs::exists(plan_file));
  const nlohmann::json plan = read_json(plan_file);
  EXPECT_EQ(plan["kind"], "edit");
  EXPECT_EQ(plan["task"], 0);
  EXPECT_EQ(plan["constraints"], "on");
  EXPECT_EQ(plan["plugin"], "lp");
  EXPECT_EQ(plan["status"], "converged");
  ASSERT_EQ(plan["user_values"].size(), 1u);
  const double before = plan["user_values"][0]["before"].get<double>();
  EXPECT_NEAR(plan["user_values"][0]["value"].get<double>(), 1.2 * before, 1e-12);
  const nlohmann::json* wheel = find_handle(plan, "wheel-front-left:radial");
  ASSERT_NE(wheel, nullptr);
  EXPECT_EQ((*wheel)["role"], "user-edited");
  EXPECT_NEAR((*wheel)["values"]["r"].get<double>(), 1.2 * before, 1e-12);
  const nlohmann::json* pair = find_handle(plan, "wheel-front-right:radial");
  ASSERT_NE(pair, nullptr);
  EXPECT_EQ((*pair)["role"], "anchored");
  // The anchor keeps its place (anchor_holds: place) and its radius follows the edited wheel's.
  for (const char* pose : {"tx", "tz"}) EXPECT_EQ((*pair)["values"][pose], (*pair)["before"][pose]) << pose;
  EXPECT_NEAR((*pair)["values"]["r"].get<double>(), 1.2 * (*pair)["before"]["r"].get<double>(), 0.02 * before);
  // Every system-set handle carries the statistics behind each of its variables.
  int system = 0;
  for (const auto& h : plan["handles"]) {
    if (h["role"] != "system-set") continue;
    ++system;
    // A named copy: items() of the temporary that value() returns would outlive it.
    const nlohmann::json provenance = h.value("provenance", nlohmann::json::object());
    for (const auto& [dof, terms] : provenance.items()) {
      // A learned conditional, or the tie-break that holds the DOF at its value (stay).
      for (const auto& t : terms) {
        const std::string label = t["label"].get<std::string>();
        EXPECT_TRUE(label.rfind("P(", 0) == 0 || label.rfind("stay(", 0) == 0) << dof << ": " << label;
      }
    }
  }
  EXPECT_GT(system, 0);
  EXPECT_LE(plan["objective"].get<double>(), plan["objective_before"].get<double>());

  const nlohmann::json alter = read_json(r.out / "edits" / "1-car-01" / "edit_plan.json");
  EXPECT_EQ(alter["kind"], "alter");
  EXPECT_LT(alter["objective"].get<double>(), alter["objective_before"].get<double>());

  const nlohmann::json results = read_json(r.out / "results.json");
  const nlohmann::json& m = results["metrics"];
  EXPECT_EQ(m["propagate.tasks"], 2);
  ASSERT_TRUE(m.contains("propagate.seconds_median"));
  EXPECT_GE(m["propagate.seconds_median"].get<double>(), 0.0);
  EXPECT_EQ(m["propagate.violations_before"].get<std::size_t>(),
            plan["violations_before"].size() + alter["violations_before"].size());
  EXPECT_EQ(m["propagate.violations_after"].get<std::size_t>(),
            plan["violations_after"].size() + alter["violations_after"].size());
  // A violation is flagged when one of its handles was left untouched.
  std::size_t constrained = 0;
  for (const nlohmann::json* p : {&plan, &alter}) {
    std::map<int, std::string> role;
    for (const auto& h : (*p)["handles"]) role[h["handle"].get<int>()] = h["role"].get<std::string>();
    for (const auto& v : (*p)["violations_after"]) {
      const bool untouched = role.at(v["dependent_handle"].get<int>()) == "untouched" ||
                             role.at(v["source_handle"].get<int>()) == "untouched";
      EXPECT_EQ(v["untouched"].get<bool>(), untouched) << v.dump();
      constrained += untouched ? 0 : 1;
    }
  }
  EXPECT_EQ(m["propagate.violations_after_constrained"].get<std::size_t>(), constrained);
  bool listed = false;
  for (const auto& p : results["products"]) listed = listed || p == "edits/";
  EXPECT_TRUE(listed);
  // The resolved pipeline keeps the tasks and the propagation options, and loads again.
  const std::string resolved = read_file((r.out / "resolved.yaml").string());
  EXPECT_NE(resolved.find("+20%"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("soft_sigmas"), std::string::npos) << resolved;
  auto again = run_cohandle(kPluginPath + "validate '" + (r.out / "resolved.yaml").string() + "'");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  // cohandle inspect-edit summarises the plans.
  auto inspect = run_cohandle("inspect-edit '" + r.out.string() + "'");
  ASSERT_EQ(inspect.exit_code, 0) << inspect.err;
  EXPECT_NE(inspect.out.find("Task 0: edit on 'car-03', constraints on, solver lp"), std::string::npos)
      << inspect.out;
  EXPECT_NE(inspect.out.find("wheel-front-left:radial r"), std::string::npos) << inspect.out;
  EXPECT_NE(inspect.out.find("Task 1: alter on 'car-01'"), std::string::npos) << inspect.out;
  EXPECT_NE(inspect.out.find("Soft constraints violated (|z| > 3)"), std::string::npos) << inspect.out;
  auto one = run_cohandle("inspect-edit --task 1 --json '" + r.out.string() + "'");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_EQ(nlohmann::json::parse(one.out).at(0)["kind"], "alter");
  EXPECT_EQ(run_cohandle("inspect-edit --task 7 '" + r.out.string() + "'").exit_code, 2);
  EXPECT_EQ(run_cohandle("inspect-edit '" + dir.path().string() + "'").exit_code, 2);
}

TEST(PipelineTasks, several_edits_on_adjacent_handles_the_later_wins_and_the_plan_says_so) {
  TempDir dir;
  RunResult r = run(dir, pipeline("  - edit:\n"
                            "      shape: car-02\n"
                            "      edits:\n"
                            "        - { handle: \"housing-front-left:+z\", set: { sx: \"+5%\" } }\n"
                            "        - { handle: \"housing-front-left:+y\", set: { sz: \"-0.01\" } }\n",
                            "{ mode: start }"),
              false);
  ASSERT_EQ(r.result.exit_code, 0) << r.result.err;
  EXPECT_NE(r.result.err.find("note: tasks[0]: edit 0 on 'housing-front-left:+z' is overridden by edit 1"),
            std::string::npos)
      << r.result.err;
  const nlohmann::json plan = read_json(r.out / "edits" / "0-car-02" / "edit_plan.json");
  ASSERT_EQ(plan["user_values"].size(), 1u) << plan["notes"].dump();
  EXPECT_EQ(plan["user_values"][0]["handle_name"], "housing-front-left:+y");
  bool told = false;
  for (const auto& n : plan["notes"]) {
    told = told || n.get<std::string>().find("edit 0 on 'housing-front-left:+z' is overridden by edit 1") != std::string::npos;
  }
  EXPECT_TRUE(told) << plan["notes"].dump();
  EXPECT_EQ((*find_handle(plan, "housing-front-left:+z"))["role"], "untouched");
}

TEST(PipelineTasks, constraint_modes_refuse_or_report_a_fixed_dof) {
  TempDir dir;
  const std::string task = "  - edit: { shape: car-02, handle: \"body:+x\", set: { tx: \"+0.1\" } }\n";
  RunResult on = run(dir, pipeline(task));
  EXPECT_EQ(on.result.exit_code, 2);
  EXPECT_NE(on.result.err.find("p.yaml:11:11: error: tasks[0] (edit on 'car-02') edit 0 ('body:+x'): DOF 'tx' of handle 'body:+x' is fixed"),
            std::string::npos)
      << on.result.err;
  EXPECT_NE(on.result.err.find("below the threshold 0.05"), std::string::npos) << on.result.err;
  EXPECT_FALSE(fs::exists(on.out));  // nothing partial
  RunResult ranges = run(dir, pipeline(task, "{ mode: start }", "  propagation: { constraints: ranges }\n"));
  ASSERT_EQ(ranges.result.exit_code, 0) << ranges.result.err;
  const nlohmann::json plan = read_json(ranges.out / "edits" / "0-car-02" / "edit_plan.json");
  EXPECT_EQ(plan["constraints"], "ranges");
  EXPECT_TRUE(plan["user_values"][0]["beyond_range"].get<bool>());
  EXPECT_NE(plan["notes"][0].get<std::string>().find("beyond its range"), std::string::npos);
}

TEST(PipelineTasks, errors_after_learning_name_the_task_and_leave_nothing) {
  TempDir dir;
  RunResult unknown = run(dir, pipeline("  - edit: { shape: car-03, handle: \"wheel-frnt-left:radial\", set: { r: 0.1 } }\n"));
  EXPECT_EQ(unknown.result.exit_code, 2);
  EXPECT_NE(unknown.result.err.find("tasks[0] (edit on 'car-03') edit 0 ('wheel-frnt-left:radial'): unknown handle"),
            std::string::npos)
      << unknown.result.err;
  EXPECT_NE(unknown.result.err.find("did you mean 'wheel-front-left:radial'"), std::string::npos) << unknown.result.err;
  EXPECT_FALSE(fs::exists(unknown.out));
  RunResult plane = run(dir, pipeline("  - edit: { shape: car-03, handle: \"body:+x\", set: { r: 0.1 } }\n"));
  EXPECT_EQ(plane.result.exit_code, 2);
  EXPECT_NE(plane.result.err.find("handle 'body:+x' (plane) has no DOF 'r'"), std::string::npos) << plane.result.err;
  RunResult model = run(dir, pipeline("  - alter: { shape: car-99 }\n"));
  EXPECT_EQ(model.result.exit_code, 2);
  EXPECT_NE(model.result.err.find("p.yaml:11:12: error: tasks[0] (alter on 'car-99'): model 'car-99' is not in the collection"),
            std::string::npos)
      << model.result.err;
  RunResult failing = run(dir, pipeline("  - alter: { shape: car-01 }\n", "{ fail: true }"));
  EXPECT_EQ(failing.result.exit_code, 3);
  EXPECT_NE(failing.result.err.find("solve failed on purpose"), std::string::npos) << failing.result.err;
  EXPECT_FALSE(fs::exists(failing.out));
}

TEST(PipelineTasks, malformed_tasks_are_reported_at_their_place) {
  TempDir dir;
  auto errors = [&](const std::string& tasks, const std::string& stages = "") {
    write_file(dir / "p.yaml", pipeline(tasks, "{ mode: start }", stages));
    auto r = run_cohandle(kPluginPath + "validate p.yaml", dir.path().string());
    EXPECT_EQ(r.exit_code, tasks.empty() && stages.empty() ? 0 : 2) << r.err;
    return r.err;
  };
  std::string e = errors("  - edit: { shape: car-01, handle: \"body:+x\", set: { rr: 0.1 } }\n");
  EXPECT_NE(e.find("p.yaml:11:54: error: tasks[0].edit.set.rr: unknown DOF 'rr' (did you mean"), std::string::npos) << e;
  e = errors("  - edit: { shape: car-01, handle: \"body:+x\", set: { sx: abc } }\n");
  EXPECT_NE(e.find("p.yaml:11:58: error: tasks[0].edit.set.sx: a value of sx is a number"), std::string::npos) << e;
  e = errors("  - edit: { shape: car-01, handle: \"body:+x\", set: { sx: \"20%\" } }\n");
  EXPECT_NE(e.find("a percentage needs its sign"), std::string::npos) << e;
  e = errors("  - edit: { handle: \"body:+x\", set: { sx: 0.1 } }\n");
  EXPECT_NE(e.find("tasks[0].edit: missing 'shape'"), std::string::npos) << e;
  e = errors("  - edit: { shape: car-01 }\n");
  EXPECT_NE(e.find("tasks[0].edit: missing the edit"), std::string::npos) << e;
  e = errors("  - edit: { shape: car-01, handle: a, set: { sx: 1 }, edits: [] }\n");
  EXPECT_NE(e.find("give either 'handle' and 'set' (one edit) or 'edits' (a list), not both"), std::string::npos) << e;
  e = errors("  - edit: { shape: car-01, edits: [ { handle: a, set: { sx: 1 }, sets: 2 } ] }\n");
  EXPECT_NE(e.find("tasks[0].edit.edits[0].sets: unknown key (did you mean 'set'?)"), std::string::npos) << e;
  e = errors("  - alter: { shape: car-01, colour: red }\n");
  EXPECT_NE(e.find("tasks[0].alter.colour: unknown key"), std::string::npos) << e;
  e = errors("  - alter: { shape: car-01 }\n", "  propagation: { constraints: maybe, sigmas: 2 }\n");
  EXPECT_NE(e.find("stages.propagation.constraints"), std::string::npos) << e;
  EXPECT_NE(e.find("stages.propagation.sigmas: unknown parameter"), std::string::npos) << e;
}

TEST(PipelineTasks, the_schema_describes_tasks_and_the_propagation_options) {
  auto r = run_cohandle(kPluginPath + "schema");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json schema = nlohmann::json::parse(r.out);
  const nlohmann::json& tasks = schema["properties"]["tasks"];
  EXPECT_FALSE(tasks.contains("maxItems"));
  ASSERT_EQ(tasks["items"]["oneOf"].size(), 6u);
  EXPECT_TRUE(tasks["items"]["oneOf"][0]["properties"].contains("edit"));
  EXPECT_TRUE(tasks["items"]["oneOf"][1]["properties"].contains("alter"));
  EXPECT_TRUE(tasks["items"]["oneOf"][2]["properties"].contains("semantic"));
  EXPECT_TRUE(tasks["items"]["oneOf"][3]["properties"].contains("co-deform"));
  EXPECT_TRUE(tasks["items"]["oneOf"][4]["properties"].contains("style-transfer"));
  EXPECT_TRUE(tasks["items"]["oneOf"][5]["properties"].contains("reconstruct"));
  const nlohmann::json& edit = tasks["items"]["oneOf"][0]["properties"]["edit"];
  EXPECT_EQ(edit["properties"]["silhouette"]["properties"]["view"]["enum"], (nlohmann::json{"side", "top", "front"}));
  EXPECT_EQ(edit["properties"]["silhouette"]["required"], (nlohmann::json{"view", "points"}));
  EXPECT_FALSE(tasks["items"]["oneOf"][1]["properties"]["alter"]["properties"].contains("silhouette"));
  const nlohmann::json& propagation = schema["properties"]["stages"]["properties"]["propagation"];
  EXPECT_EQ(propagation["properties"]["constraints"]["enum"], (nlohmann::json{"off", "on", "ranges"}));
  EXPECT_EQ(propagation["properties"]["soft_sigmas"]["default"], 3.0);
  EXPECT_TRUE(schema["properties"]["stages"]["properties"].contains("propagate"));
}

TEST(PipelineTasks, the_shipped_edit_pipeline_validates_with_a_propagator_in_place_of_sqp) {
  const std::string file = std::string(COHANDLE_SOURCE_DIR) + "/pipelines/yk14-cars-edit.yaml";
  auto r = run_cohandle(kPluginPath + "validate '" + file + "' --set stages.propagate.plugin=test-propagator");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(PipelineTasks, the_shipped_edit_pipeline_runs_with_sqp) {
  if (run_cohandle("plugins inspect sqp").exit_code != 0) GTEST_SKIP() << "the sqp solver plugin is not built";
  TempDir dir;
  const std::string file = std::string(COHANDLE_SOURCE_DIR) + "/pipelines/yk14-cars-edit.yaml";
  auto r = run_cohandle("run --quiet --no-cache --out '" + (dir / "out") + "' '" + file + "' --set stages.propagate.plugin=sqp");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json plan = read_json(dir.path() / "out" / "edits" / "0-car-03" / "edit_plan.json");
  EXPECT_EQ(plan["plugin"], "sqp");
  EXPECT_LE(plan["objective"].get<double>(), plan["objective_before"].get<double>() + 1e-9);
}
