// Semantic parameters (HS19 §3): the `semantic:` bindings and `semantic` tasks, checked when the
// pipeline loads and against the learned model, and run end to end as edits of the bound DOFs.
#include <filesystem>
#include <type_traits>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cohandle/pipeline/pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "support/plugin_stages.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace cohandle;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

PluginHost& host() { return cohandle::test::build_plugin_host(); }

// Five generated cars through the shipped analysis stages and the test propagator; `semantic`
// and `tasks` are the sections' bodies.
std::string pipeline(const std::string& semantic, const std::string& tasks) {
  return "version: 1\n"
         "name: semantic-test\n"
         "collection: { generate: cars, count: 5, seed: 1 }\n"
         "stages:\n"
         "  segment: { plugin: given-labels }\n"
         "  abstract: { plugin: primitive-fit }\n"
         "  cluster: { plugin: constrained-mean-shift }\n"
         "  propagate: { plugin: lp }\n"
         "  propagation: { constraints: ranges }\n"
         "output: { segments: false }\n"
         "semantic:\n" + semantic +
         "tasks:\n" + tasks;
}

const std::string kBindings =
    "  front-wheel.radius: \"wheel-front-left:radial r\"\n"
    "  body.length: \"body:+x sz\"\n"
    "  body.width: \"body:+x sx\"\n";

std::string load_errors(const std::string& yaml, Pipeline* out = nullptr) {
  TempDir dir;
  write_file(dir / "p.yaml", yaml);
  try {
    Pipeline p = load_pipeline(dir / "p.yaml", {}, host());
    if (out) *out = p;
    return "";
  } catch (const PipelineError& e) {
    std::string text = e.what();
    for (std::size_t at; (at = text.find(dir / "p.yaml")) != std::string::npos;) text.replace(at, (dir / "p.yaml").size(), "p.yaml");
    return text;
  }
}

struct RunResult {
  cohandle::test::CommandResult result;
  fs::path out;
};

RunResult run(const TempDir& dir, const std::string& yaml) {
  write_file(dir / "p.yaml", yaml);
  RunResult r;
  r.out = dir.path() / "out";
  r.result = run_cohandle("run --quiet --threads 2 --out '" + r.out.string() + "' p.yaml", dir.path().string());
  return r;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p.string())); }

}  // namespace

TEST(Semantic, bindings_and_tasks_load_as_edits_of_the_bound_dofs) {
  Pipeline p;
  const std::string yaml =
      pipeline(kBindings, "  - semantic: { shape: car-03, set: { front-wheel.radius: \"+34%\", body.length: \"+15%\", body.width: 0.3 } }\n");
  ASSERT_EQ(load_errors(yaml, &p), "");
  ASSERT_EQ(p.semantic.size(), 3u);
  static_assert(std::is_same_v<Pipeline::SemanticParameter, SemanticParameter>);
  // Sorted by name.
  EXPECT_EQ(p.semantic[0].name, "body.length");
  EXPECT_EQ(p.semantic[0].handle, "body:+x");
  EXPECT_EQ(p.semantic[0].dof, "sz");
  EXPECT_EQ(p.semantic[2].name, "front-wheel.radius");
  EXPECT_EQ(p.semantic[2].handle, "wheel-front-left:radial");
  EXPECT_EQ(p.semantic[2].dof, "r");
  EXPECT_EQ(p.semantic[2].where.line, 12);
  ASSERT_EQ(p.tasks.size(), 1u);
  const TaskSpec& task = p.tasks[0];
  EXPECT_EQ(task.task.kind, TaskKind::Semantic);
  EXPECT_EQ(task.semantic, (std::vector<std::string>{"body.length", "body.width", "front-wheel.radius"}));
  // One edit per handle: body:+x carries both of its parameters.
  ASSERT_EQ(task.task.edits.size(), 2u);
  EXPECT_EQ(task.task.edits[0].handle, "body:+x");
  ASSERT_EQ(task.task.edits[0].targets.size(), 2u);
  EXPECT_EQ(task.task.edits[0].targets[0].dof, Dof::Sz);
  EXPECT_TRUE(task.task.edits[0].targets[0].relative);
  EXPECT_DOUBLE_EQ(task.task.edits[0].targets[0].value, 0.15);
  EXPECT_EQ(task.task.edits[0].targets[1].dof, Dof::Sx);
  EXPECT_FALSE(task.task.edits[0].targets[1].relative);
  EXPECT_EQ(task.task.edits[1].handle, "wheel-front-left:radial");
  EXPECT_DOUBLE_EQ(task.task.edits[1].targets.at(0).value, 0.34);
  EXPECT_EQ(task.task.edits[1].shape_id, "car-03");
  // resolved.yaml keeps the bindings and loads back to the same pipeline.
  const std::string resolved = to_yaml(p);
  EXPECT_NE(resolved.find("front-wheel.radius: \"wheel-front-left:radial r\""), std::string::npos) << resolved;
  Pipeline again;
  ASSERT_EQ(load_errors(resolved, &again), "") << resolved;
  EXPECT_EQ(to_json(again), to_json(p));
  // The schema knows the section and the task.
  const nlohmann::json schema = pipeline_json_schema(host());
  EXPECT_TRUE(schema["properties"].contains("semantic"));
  EXPECT_NE(schema["properties"]["tasks"].dump().find("\"semantic\""), std::string::npos);
}

TEST(Semantic, malformed_bindings_and_tasks_are_reported_at_their_place) {
  std::string e = load_errors(pipeline("  front-wheel.radius: \"wheel-front-left:radial\"\n  seat.len: \"seat:+z rr\"\n"
                                       "  \"bad name\": \"body:+x sx\"\n  body.width: 3\n  good.one: \"body:+x sx\"\n",
                                       "  - semantic: { shape: car-03, set: { front-wheel.radiuss: \"+34%\" } }\n"
                                       "  - semantic: { shape: car-03, sett: {} }\n"));
  EXPECT_NE(e.find("p.yaml:12:23: error: semantic.front-wheel.radius: expected 'HANDLE DOF'"), std::string::npos) << e;
  EXPECT_NE(e.find("p.yaml:13:13: error: semantic.seat.len: unknown DOF 'rr' (did you mean"), std::string::npos) << e;
  EXPECT_NE(e.find("semantic.bad name: a semantic parameter's name is made of letters"), std::string::npos) << e;
  EXPECT_NE(e.find("semantic.body.width: expected the handle and DOF the parameter is bound to"), std::string::npos) << e;
  // The parameter that failed to bind is unknown to the task, with a suggestion among the valid ones.
  EXPECT_NE(e.find("tasks[0].semantic.set.front-wheel.radiuss: unknown semantic parameter"), std::string::npos) << e;
  EXPECT_NE(e.find("tasks[1].semantic.sett: unknown key (did you mean 'set'?)"), std::string::npos) << e;
  EXPECT_NE(e.find("tasks[1].semantic: missing 'set'"), std::string::npos) << e;
  e = load_errors(pipeline(kBindings, "  - semantic: { shape: car-03, set: { front-wheel.radiu: \"+34%\", body.length: \"34%\" } }\n"));
  EXPECT_NE(e.find("p.yaml:16:39: error: tasks[0].semantic.set.front-wheel.radiu: unknown semantic parameter 'front-wheel.radiu' "
                   "(did you mean 'front-wheel.radius'?)"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("tasks[0].semantic.set.body.length: "), std::string::npos) << e;
  EXPECT_NE(e.find("a percentage needs its sign"), std::string::npos) << e;
  // Without bindings there is nothing to set.
  const std::string no_section = "version: 1\ncollection: { generate: cars, count: 3 }\nstages:\n  segment: { plugin: given-labels }\n"
                                 "  abstract: { plugin: primitive-fit }\n  cluster: { plugin: constrained-mean-shift }\n"
                                 "  propagate: { plugin: lp }\ntasks:\n  - semantic: { shape: car-01, set: { a.b: \"+1%\" } }\n";
  e = load_errors(no_section);
  EXPECT_NE(e.find("the pipeline declares no semantic parameters"), std::string::npos) << e;
}

TEST(Semantic, a_task_sets_the_bound_dofs_singly_and_combined) {
  TempDir dir;
  RunResult r = run(dir, pipeline(kBindings,
                                  "  - semantic: { shape: car-03, set: { front-wheel.radius: \"+34%\" } }\n"
                                  "  - semantic: { shape: car-03, set: { front-wheel.radius: \"+34%\", body.length: \"+15%\" } }\n"));
  ASSERT_EQ(r.result.exit_code, 0) << r.result.err;
  const nlohmann::json single = read_json(r.out / "edits" / "0-car-03" / "edit_plan.json");
  EXPECT_EQ(single["kind"], "semantic");
  ASSERT_EQ(single["user_values"].size(), 1u);
  EXPECT_EQ(single["user_values"][0]["handle_name"], "wheel-front-left:radial");
  EXPECT_EQ(single["user_values"][0]["dof"], "r");
  EXPECT_NEAR(single["user_values"][0]["value"].get<double>(), 1.34 * single["user_values"][0]["before"].get<double>(), 1e-12);
  const nlohmann::json combined = read_json(r.out / "edits" / "1-car-03" / "edit_plan.json");
  ASSERT_EQ(combined["user_values"].size(), 2u);
  bool length = false;
  for (const auto& v : combined["user_values"]) {
    if (v["handle_name"] == "body:+x" && v["dof"] == "sz") {
      length = true;
      EXPECT_NEAR(v["value"].get<double>(), 1.15 * v["before"].get<double>(), 1e-12);
    }
  }
  EXPECT_TRUE(length) << combined["user_values"].dump();
  // resolved.yaml runs as it is.
  const std::string resolved = read_file((r.out / "resolved.yaml").string());
  EXPECT_NE(resolved.find("semantic:"), std::string::npos);
}

TEST(Semantic, bindings_are_checked_against_the_learned_model) {
  TempDir dir;
  const std::string task = "  - semantic: { shape: car-03, set: { front-wheel.radius: \"+10%\" } }\n";
  RunResult unknown = run(dir, pipeline("  front-wheel.radius: \"wheel-frnt-left:radial r\"\n", task));
  EXPECT_EQ(unknown.result.exit_code, 2);
  EXPECT_NE(unknown.result.err.find("p.yaml:12:23: error: semantic parameter 'front-wheel.radius' (\"wheel-frnt-left:radial r\"): "
                                    "unknown handle 'wheel-frnt-left:radial' (did you mean 'wheel-front-left:radial'?)"),
            std::string::npos)
      << unknown.result.err;
  EXPECT_FALSE(fs::exists(unknown.out));
  RunResult plane = run(dir, pipeline("  front-wheel.radius: \"body:+x r\"\n", task));
  EXPECT_EQ(plane.result.exit_code, 2);
  EXPECT_NE(plane.result.err.find("the handle 'body:+x' has no DOF 'r'; its DOFs: "), std::string::npos) << plane.result.err;
  EXPECT_FALSE(fs::exists(plane.out));
}
