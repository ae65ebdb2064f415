#include <gtest/gtest.h>

#include "cohandle/pipeline/pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "support/plugin_stages.h"
#include "support/test_support.h"

using namespace cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

PluginHost& host() { return cohandle::test::build_plugin_host(); }

// Loads `yaml` from a file in a temp folder and returns the error text ("" when it loads).
std::string load_errors(const std::string& yaml, const std::vector<std::string>& overrides = {},
                        Pipeline* out = nullptr) {
  TempDir dir;
  write_file(dir / "p.yaml", yaml);
  try {
    Pipeline p = load_pipeline(dir / "p.yaml", overrides, host());
    if (out) *out = p;
    return "";
  } catch (const PipelineError& e) {
    std::string text = e.what();
    // Make file names stable for the assertions.
    for (std::size_t at; (at = text.find(dir / "p.yaml")) != std::string::npos;) text.replace(at, (dir / "p.yaml").size(), "p.yaml");
    return text;
  }
}

const char* kGood =
    "version: 1\n"
    "name: t\n"
    "collection: { generate: cars, count: 3, seed: 2 }\n"
    "stages:\n"
    "  segment: { plugin: given-labels }\n";

}  // namespace

TEST(LoadPipeline, good_pipeline_resolves_defaults) {
  Pipeline p;
  ASSERT_EQ(load_errors(kGood, {}, &p), "");
  EXPECT_EQ(p.name, "t");
  EXPECT_EQ(p.collection.generate, "cars");
  EXPECT_EQ(p.collection.count, 3);
  ASSERT_EQ(p.stages.size(), 1u);
  EXPECT_EQ(p.stages[0].params["missing"], "error");
  EXPECT_EQ(p.output.format, "obj");
}

TEST(LoadPipeline, unknown_key_points_at_it_with_caret_and_suggestion) {
  std::string e = load_errors(std::string(kGood) + "outptu: { dir: x }\n");
  EXPECT_NE(e.find("p.yaml:6:1: error: outptu: unknown key (did you mean 'output'?)"), std::string::npos) << e;
  EXPECT_NE(e.find("\n  outptu: { dir: x }\n  ^"), std::string::npos) << e;
}

TEST(LoadPipeline, duplicate_key_is_rejected) {
  std::string e = load_errors(std::string(kGood) + "name: again\n");
  EXPECT_NE(e.find("p.yaml:6:1: error: name: duplicate key"), std::string::npos) << e;
}

TEST(LoadPipeline, syntax_error_names_line) {
  std::string e = load_errors("version: 1\ncollection: [a, b\nstages: {}\n");
  EXPECT_NE(e.find("p.yaml:"), std::string::npos);
  EXPECT_NE(e.find("YAML syntax"), std::string::npos) << e;
}

TEST(LoadPipeline, unknown_plugin_suggests_installed_one) {
  std::string yaml = kGood;
  yaml.replace(yaml.find("given-labels"), 12, "given-label");
  std::string e = load_errors(yaml);
  EXPECT_NE(e.find("p.yaml:5:22: error: stages.segment.plugin: no segment stage named 'given-label' (did you mean "
                   "'given-labels'?)"),
            std::string::npos)
      << e;
}

TEST(LoadPipeline, bad_plugin_param_names_key_path_value_and_choices) {
  std::string yaml = std::string(kGood);
  yaml.replace(yaml.find("{ plugin: given-labels }"), 24, "{ plugin: given-labels, params: { missing: skip } }");
  std::string e = load_errors(yaml);
  EXPECT_NE(e.find("error: stages.segment.params.missing: 'skip' is not one of: error, single-segment"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("p.yaml:5:"), std::string::npos) << e;
}

TEST(LoadPipeline, reports_every_problem_at_once) {
  std::string e = load_errors(
      "version: 2\n"
      "collection: { generate: carz, count: 0 }\n"
      "stages: { segmnt: { plugin: given-labels } }\n");
  EXPECT_NE(e.find("version: unsupported pipeline version 2"), std::string::npos) << e;
  EXPECT_NE(e.find("collection.generate: unknown family 'carz' (did you mean 'cars'?)"), std::string::npos) << e;
  EXPECT_NE(e.find("collection.count: expected an integer in [1, 100000], got 0"), std::string::npos) << e;
  EXPECT_NE(e.find("stages.segmnt: unknown stage (did you mean 'segment'?)"), std::string::npos) << e;
}

TEST(LoadPipeline, set_overrides_and_is_blamed_for_its_errors) {
  Pipeline p;
  ASSERT_EQ(load_errors(kGood, {"collection.count=5", "stages.segment.params.missing=single-segment"}, &p), "");
  EXPECT_EQ(p.collection.count, 5);
  EXPECT_EQ(p.stages[0].params["missing"], "single-segment");
  std::string e = load_errors(kGood, {"collection.count=-1"});
  EXPECT_NE(e.find("--set collection.count=-1: error: collection.count: expected an integer"), std::string::npos) << e;
  e = load_errors(kGood, {"nonsense"});
  EXPECT_NE(e.find("expected --set key.path=value"), std::string::npos) << e;
}

TEST(LoadPipeline, missing_collection_folder_is_reported) {
  std::string e = load_errors("version: 1\ncollection: { path: no-such-folder }\nstages: { segment: { plugin: given-labels } }\n");
  EXPECT_NE(e.find("p.yaml:2:21: error: collection.path: folder"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
}

TEST(LoadPipeline, tasks_need_the_cluster_and_propagate_stages) {
  std::string e = load_errors(std::string(kGood) +
                              "tasks:\n  - edit: { shape: car-01, handle: \"body:+x\", set: { sx: \"+5%\" } }\n");
  EXPECT_NE(e.find("p.yaml:6:1: error: tasks: tasks need the 'cluster' stage"), std::string::npos) << e;
  EXPECT_NE(e.find("tasks need the 'propagate' stage"), std::string::npos) << e;
  // The form of a task is checked whatever the stages.
  e = load_errors(std::string(kGood) + "tasks:\n  - edti: { shape: car-01 }\n");
  EXPECT_NE(e.find("p.yaml:7:5: error: tasks[0].edti: unknown task kind 'edti' (did you mean 'edit'?)"), std::string::npos)
      << e;
}

TEST(LoadPipeline, silhouette_edits_are_checked_where_they_are_written) {
  const std::string yaml = std::string(kGood) +
                           "tasks:\n"
                           "  - edit: { shape: car-01, handle: \"body:+y\", silhouette: { view: side, points: [[0, 0]] } }\n"
                           "  - edit:\n"
                           "      shape: car-01\n"
                           "      handle: \"body:+y\"\n"
                           "      silhouette:\n"
                           "        view: back\n"
                           "        points: [[0, 0], [0.5, 1e999], [0.4, 0.1], [0.2, 0.1], [1, x]]\n"
                           "        spcae: handle\n"
                           "  - alter: { shape: car-01, handle: \"body:+y\", silhouette: { view: side, points: [[0, 0], [1, 0]] } }\n";
  const std::string e = load_errors(yaml);
  EXPECT_NE(e.find("p.yaml:7:81: error: tasks[0].edit.silhouette.points: expected at least 2 points"), std::string::npos) << e;
  EXPECT_NE(e.find("p.yaml:12:15: error: tasks[1].edit.silhouette.view: expected one of side, top, front, got 'back'"),
            std::string::npos)
      << e;
  // A number beyond a double stays a string (it used to escape as an internal error).
  EXPECT_NE(e.find("tasks[1].edit.silhouette.points[1]: expected a point [u, v] of two numbers, got [0.5,\"1e999\"]"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("tasks[1].edit.silhouette.points[3]: u must increase strictly"), std::string::npos) << e;
  EXPECT_NE(e.find("tasks[1].edit.silhouette.points[4]: expected a point [u, v] of two numbers"), std::string::npos) << e;
  EXPECT_NE(e.find("tasks[1].edit.silhouette.spcae: unknown key (did you mean 'space'?)"), std::string::npos) << e;
  EXPECT_NE(e.find("tasks[2].alter.silhouette: a silhouette is a free-form edit"), std::string::npos) << e;
  // A silhouette alone is an edit; with the default space, outline and far side.
  Pipeline p;
  const std::string good = std::string(kGood) +
                           "  abstract: { plugin: primitive-fit }\n  cluster: { plugin: constrained-mean-shift }\n  propagate: { plugin: sqp }\n"
                           "tasks:\n"
                           "  - edit: { shape: car-01, handle: \"body:+y\", silhouette: { view: top, points: [[0, 0], [1, 0.1]] } }\n";
  ASSERT_EQ(load_errors(good, {}, &p), "");
  ASSERT_EQ(p.tasks.size(), 1u);
  const Edit& edit = p.tasks[0].task.edits.at(0);
  EXPECT_TRUE(edit.targets.empty());
  ASSERT_TRUE(edit.silhouette.has_value());
  EXPECT_EQ(edit.silhouette->view, "top");
  EXPECT_EQ(edit.silhouette->space, "handle");
  EXPECT_EQ(edit.silhouette->outline, "upper");
  EXPECT_EQ(edit.silhouette->far_side, "stay");
  EXPECT_EQ(edit.silhouette->points.size(), 2u);
  // resolved.yaml keeps it.
  const std::string resolved = to_yaml(p);
  EXPECT_NE(resolved.find("silhouette"), std::string::npos) << resolved;
  Pipeline again;
  ASSERT_EQ(load_errors(resolved, {}, &again), "") << resolved;
  EXPECT_EQ(to_json(again), to_json(p));
  ASSERT_TRUE(again.tasks.at(0).task.edits.at(0).silhouette.has_value());
  EXPECT_EQ(again.tasks[0].task.edits[0].silhouette->points, edit.silhouette->points);
}

TEST(LoadPipeline, resolved_yaml_loads_back_to_the_same_pipeline) {
  Pipeline p;
  ASSERT_EQ(load_errors(kGood, {}, &p), "");
  std::string resolved = to_yaml(p);
  Pipeline again;
  ASSERT_EQ(load_errors(resolved, {}, &again), "") << resolved;
  EXPECT_EQ(to_json(again), to_json(p));
}

TEST(PipelineSchema, lists_plugin_parameters) {
  nlohmann::json s = pipeline_json_schema(host());
  std::string text = s.dump();
  EXPECT_NE(text.find("given-labels"), std::string::npos);
  EXPECT_NE(text.find("single-segment"), std::string::npos);
  EXPECT_EQ(s["properties"]["version"]["const"], 1);
}

TEST(LoadPipeline, relative_collection_path_of_a_file_named_without_folder) {
  // `cohandle validate p.yaml` from the pipeline's own folder: the file has no parent folder.
  TempDir dir;
  write_file(dir / "p.yaml",
             "version: 1\ncollection: { path: models }\nstages: { segment: { plugin: given-labels } }\n");
  write_file(dir / "models/a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  auto r = cohandle::test::run_cohandle("validate p.yaml", dir.path().string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "ok\n");
}

// `collection.parameters`: changed distributions of a generated family's independent parameters.
TEST(LoadPipeline, a_generated_collection_takes_changed_parameter_distributions) {
  Pipeline p;
  ASSERT_EQ(load_errors("version: 1\ncollection: { generate: cars, count: 3, parameters: { wheel_radius: { mean: 0.4, "
                        "std: 0.015 }, length: 5 } }\nstages:\n  segment: { plugin: given-labels }\n",
                        {}, &p),
            "");
  ASSERT_EQ(p.collection.parameters.size(), 2u);
  EXPECT_EQ(p.collection.parameters.at("wheel_radius").mean, 0.4);
  EXPECT_EQ(p.collection.parameters.at("wheel_radius").std, 0.015);
  EXPECT_EQ(p.collection.parameters.at("length").mean, 5.0);
  EXPECT_EQ(p.collection.parameters.at("length").std, 0.35);  // the family's own spread
  // resolved.yaml keeps them, so that the run can be repeated.
  EXPECT_EQ(to_json(p)["collection"]["parameters"]["wheel_radius"]["mean"], 0.4);
  // A coupled parameter, an unknown one, a bad std, and a folder collection are errors.
  std::string e = load_errors("version: 1\ncollection: { generate: cars, parameters: { housing_radius: 0.5 } }\n"
                              "stages:\n  segment: { plugin: given-labels }\n");
  EXPECT_NE(e.find("collection.parameters.housing_radius"), std::string::npos) << e;
  EXPECT_NE(e.find("follows 'wheel_radius'"), std::string::npos) << e;
  e = load_errors("version: 1\ncollection: { generate: cars, parameters: { wheel_size: 0.5 } }\n"
                  "stages:\n  segment: { plugin: given-labels }\n");
  EXPECT_NE(e.find("unknown parameter 'wheel_size'"), std::string::npos) << e;
  e = load_errors("version: 1\ncollection: { generate: cars, parameters: { length: { mean: 5, std: -1 } } }\n"
                  "stages:\n  segment: { plugin: given-labels }\n");
  EXPECT_NE(e.find("collection.parameters.length.std"), std::string::npos) << e;
  e = load_errors("version: 1\ncollection: { path: ., parameters: { length: 5 } }\nstages:\n  segment: { plugin: given-labels }\n");
  EXPECT_NE(e.find("collection.parameters: only for 'generate' collections"), std::string::npos) << e;
}
