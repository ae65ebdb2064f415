// End-to-end tests of the cohandle command: exit codes, messages and outputs.
#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cohandle/version.h"
#include "support/test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::run_command;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

const std::string kPipelines = std::string(COHANDLE_SOURCE_DIR) + "/pipelines";

std::string small_pipeline(const std::string& extra = "") {
  return "version: 1\nname: small\ncollection: { generate: cars, count: 4, seed: 3 }\n"
         "stages:\n  segment: { plugin: given-labels }\n" + extra;
}

}  // namespace

TEST(Cli, version_names_the_plugin_abi) {
  auto r = run_cohandle("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("cohandle 0."), std::string::npos) << r.out;
  std::string abi = "(plugin ABI " + std::to_string(COHANDLE_PLUGIN_ABI_MAJOR) + "." +
                    std::to_string(COHANDLE_PLUGIN_ABI_MINOR) + ")";
  EXPECT_NE(r.out.find(abi), std::string::npos) << r.out;
}

TEST(Cli, every_command_has_help) {
  for (const char* cmd : {"", "plugins", "plugins list", "plugins inspect", "plugins check", "validate", "run", "generate",
                          "schema", "inspect-edit"}) {
    auto r = run_cohandle(std::string(cmd) + " --help");
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd << ": " << r.out;
  }
}

TEST(Cli, unknown_option_is_invalid_input) {
  EXPECT_EQ(run_cohandle("run --no-such-flag x.yaml").exit_code, 2);
}

TEST(Cli, a_command_group_without_its_subcommand_names_them) {
  auto r = run_cohandle("plugins");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cohandle plugins needs a subcommand: list, inspect or check"), std::string::npos) << r.err;
  r = run_cohandle("cache");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cohandle cache needs a subcommand: info, clear or prune"), std::string::npos) << r.err;
  r = run_cohandle("plugins lst");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown command 'cohandle plugins lst' (did you mean 'list'?)"), std::string::npos) << r.err;
}

TEST(Cli, plugins_list_and_inspect_show_given_labels) {
  auto list = run_cohandle("plugins list");
  EXPECT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("given-labels"), std::string::npos) << list.out;
  auto json = run_cohandle("plugins list --json");
  ASSERT_EQ(json.exit_code, 0);
  nlohmann::json j = nlohmann::json::parse(json.out);
  bool found = false;
  for (const auto& p : j["plugins"]) found = found || p["name"] == "given-labels";
  EXPECT_TRUE(found) << json.out;
  auto inspect = run_cohandle("plugins inspect given-labels");
  EXPECT_EQ(inspect.exit_code, 0) << inspect.err;
  EXPECT_NE(inspect.out.find("missing"), std::string::npos) << inspect.out;
  EXPECT_NE(inspect.out.find("single-segment"), std::string::npos) << inspect.out;
  auto unknown = run_cohandle("plugins inspect given-lables");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("did you mean 'given-labels'"), std::string::npos) << unknown.err;
}

TEST(Cli, validate_prints_ok_or_the_errors) {
  TempDir dir;
  write_file(dir / "good.yaml", small_pipeline());
  auto good = run_cohandle("validate '" + (dir / "good.yaml") + "'");
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_EQ(good.out, "ok\n");
  write_file(dir / "bad.yaml", small_pipeline("output: { format: stl }\n"));
  auto bad = run_cohandle("validate '" + (dir / "bad.yaml") + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find(dir / "bad.yaml:6:19: error: output.format: 'stl' is not one of: obj, ply, glb"),
            std::string::npos)
      << bad.err;
  auto missing = run_cohandle("validate '" + (dir / "none.yaml") + "'");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.yaml"), std::string::npos);
}

TEST(Cli, validate_checks_a_sweep_file_and_each_of_its_runs) {
  TempDir dir;
  write_file(dir / "good.yaml", small_pipeline());
  write_file(dir / "s.yaml", "version: 1\nname: grid\npipeline: good.yaml\ngrid:\n  seed: [1, 2, 3]\n");
  auto good = run_cohandle("validate s.yaml", dir.path().string());
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("ok: sweep grid, 3 runs of "), std::string::npos) << good.out;
  write_file(dir / "t.yaml", "version: 1\nname: grid\npipeline: good.yaml\ngrid:\n  output.format: [obj, stl]\n");
  auto bad = run_cohandle("validate t.yaml", dir.path().string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("t.yaml:5:24: error: grid.output.format[1]: the pipeline rejects this"), std::string::npos) << bad.err;
  auto set = run_cohandle("validate s.yaml --set seed=4", dir.path().string());
  EXPECT_EQ(set.exit_code, 2);
  EXPECT_NE(set.err.find("is a sweep file: --set applies to pipelines"), std::string::npos) << set.err;
  EXPECT_FALSE(fs::exists(dir / "runs")) << "validate runs nothing";
}

TEST(Cli, run_writes_results_resolved_pipeline_and_segments) {
  TempDir dir;
  write_file(dir / "p.yaml", small_pipeline());
  auto r = run_cohandle("run '" + (dir / "p.yaml") + "' --out '" + (dir / "out") + "' --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json results = nlohmann::json::parse(read_file(dir / "out/results.json"));
  EXPECT_EQ(results["metrics"]["collection.shapes"], 4);
  EXPECT_GE(results["metrics"]["segment.segments"].get<int>(), 5);  // body and four wheels at least
  EXPECT_EQ(results["metrics"]["segment.truth_part_agreement"], 1.0);
  EXPECT_EQ(results["stages"][1]["plugin"], "given-labels");
  EXPECT_TRUE(results["stages"][1]["seconds"].is_number());
  std::string resolved = read_file(dir / "out/resolved.yaml");
  EXPECT_NE(resolved.find("missing: \"error\""), std::string::npos) << resolved;
  EXPECT_TRUE(fs::exists(dir / "out/segments/car-00/body.obj"));
  // Progress goes to stderr as plain lines when it is not a terminal.
  EXPECT_NE(r.err.find("segment: 4/4 shapes"), std::string::npos) << r.err;
}

TEST(Cli, results_do_not_depend_on_thread_count) {
  TempDir dir;
  write_file(dir / "p.yaml", small_pipeline());
  ASSERT_EQ(run_cohandle("run '" + (dir / "p.yaml") + "' --quiet --threads 1 --out '" + (dir / "a") + "'").exit_code, 0);
  ASSERT_EQ(run_cohandle("run '" + (dir / "p.yaml") + "' --quiet --threads 2 --out '" + (dir / "b") + "'").exit_code, 0);
  EXPECT_EQ(read_file(dir / "a/segmentation.json"), read_file(dir / "b/segmentation.json"));
  EXPECT_EQ(read_file(dir / "a/segments/car-02/body.obj"), read_file(dir / "b/segments/car-02/body.obj"));
  auto ja = nlohmann::json::parse(read_file(dir / "a/results.json"));
  auto jb = nlohmann::json::parse(read_file(dir / "b/results.json"));
  EXPECT_EQ(ja["metrics"], jb["metrics"]);
}

TEST(Cli, failed_run_leaves_no_output) {
  TempDir dir;
  write_file(dir / "models/a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\ng body\nf 1 2 3\n");
  write_file(dir / "models/b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\ng body\nf 1 2 9\n");
  write_file(dir / "p.yaml", "version: 1\ncollection: { path: models }\nstages: { segment: { plugin: given-labels } }\n");
  auto r = run_cohandle("run '" + (dir / "p.yaml") + "' --out '" + (dir / "out") + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("b.obj"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".out.tmp"), std::string::npos) << e.path();
  }
}

TEST(Cli, unlabelled_collection_is_a_clear_input_error) {
  TempDir dir;
  write_file(dir / "models/a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  write_file(dir / "p.yaml", "version: 1\ncollection: { path: models }\nstages: { segment: { plugin: given-labels } }\n");
  auto r = run_cohandle("run '" + (dir / "p.yaml") + "' --out '" + (dir / "out") + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("has no part labels"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  auto ok = run_cohandle("run '" + (dir / "p.yaml") + "' --quiet --set stages.segment.params.missing=single-segment --out '" +
                         (dir / "out") + "'");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(dir / "out/segments/a/whole.obj"));
}

TEST(Cli, refuses_to_replace_a_folder_that_is_not_a_run) {
  TempDir dir;
  write_file(dir / "p.yaml", small_pipeline());
  write_file(dir / "precious/notes.txt", "keep me");
  auto r = run_cohandle("run '" + (dir / "p.yaml") + "' --quiet --out '" + (dir / "precious") + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a cohandle run folder"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(dir / "precious/notes.txt"), "keep me");
}

TEST(Cli, kenney_cars_pipeline_segments_all_twenty_models) {
  TempDir dir;
  auto r = run_cohandle("run '" + kPipelines + "/kenney-cars.yaml' --quiet --out '" + (dir / "out") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json results = nlohmann::json::parse(read_file(dir / "out/results.json"));
  EXPECT_EQ(results["metrics"]["collection.shapes"], 20);
  nlohmann::json seg = nlohmann::json::parse(read_file(dir / "out/segmentation.json"));
  std::vector<std::string> names = seg["segment_names"];
  for (const char* part : {"body", "wheel-front-left", "wheel-back-right", "spoiler", "shovel"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), part), names.end()) << part;
  }
  // Left and right wheels are recognised as mirrored pairs.
  EXPECT_GE(results["metrics"]["segment.symmetric_pairs"].get<int>(), 3);
  EXPECT_TRUE(fs::exists(dir / "out/segments/sedan/wheel-front-left.obj"));

  // The learned model: wheels are cylinders, left and right wheels are each other's symmetric
  // pair, and the front wheels' radii are coupled.
  nlohmann::json model = nlohmann::json::parse(read_file(dir / "out/handles.json"));
  auto handle_index = [&](const std::string& name) {
    for (std::size_t i = 0; i < model["handles"].size(); ++i) {
      if (model["handles"][i]["name"] == name) return static_cast<int>(i);
    }
    return -1;
  };
  const int front_left = handle_index("wheel-front-left:radial");
  const int front_right = handle_index("wheel-front-right:radial");
  ASSERT_GE(front_left, 0);
  ASSERT_GE(front_right, 0);
  for (const char* wheel : {"wheel-front-left:radial", "wheel-front-right:radial", "wheel-back-left:radial",
                            "wheel-back-right:radial"}) {
    int h = handle_index(wheel);
    ASSERT_GE(h, 0) << wheel;
    EXPECT_EQ(model["handles"][h]["family"], "cylinder") << wheel;
  }
  EXPECT_EQ(model["handles"][front_left]["symmetric_pair"], front_right);
  bool coupled = false;
  for (const auto& c : model["conditionals"]) {
    coupled = coupled || (c["dependent_handle"] == front_right && c["source_handle"] == front_left &&
                          c["dependent_dof"] == "r" && c["source_dof"] == "r" && c["correlation"].get<double>() > 0.9);
  }
  EXPECT_TRUE(coupled) << "no conditional r(front-right) | r(front-left)";
}

TEST(Cli, demo_pipeline_validates) {
  auto r = run_cohandle("validate '" + kPipelines + "/demo.yaml'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(Cli, generate_writes_models_and_truth) {
  TempDir dir;
  auto r = run_cohandle("generate cars --count 3 --seed 5 --out '" + (dir / "cars") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "cars/truth.json"));
  EXPECT_TRUE(fs::exists(dir / "cars/car-02.obj"));
  auto again = run_cohandle("generate cars --count 3 --seed 5 --out '" + (dir / "cars") + "'");
  EXPECT_EQ(again.exit_code, 2) << "a non-empty folder must be refused";
  auto bad = run_cohandle("generate boats --count 3 --out '" + (dir / "boats") + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("cars"), std::string::npos) << "the message lists the known families: " << bad.err;
  auto typo = run_cohandle("generate carz --count 3 --out '" + (dir / "carz") + "'");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("unknown family 'carz' (did you mean 'cars'?)"), std::string::npos) << typo.err;
  EXPECT_FALSE(fs::exists(dir / "carz"));
}

TEST(Cli, schema_is_json_with_plugin_parameters) {
  auto r = run_cohandle("schema");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json s = nlohmann::json::parse(r.out);
  EXPECT_EQ(s["$schema"], "http://json-schema.org/draft-07/schema#");
  EXPECT_NE(r.out.find("single_segment_name"), std::string::npos);
}

TEST(Cli, schema_covers_plugins_on_the_environment_search_path) {
  const std::string fixture = std::string(COHANDLE_TEST_PLUGIN_DIR) + "/good";
  auto r = run_command("env -u COHANDLE_PLUGIN_PATH '" + std::string(COHANDLE_EXE) + "' schema");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("test-segmenter"), std::string::npos) << "the fixture is not on the default search path";
  auto with = run_command("env COHANDLE_PLUGIN_PATH='" + fixture + "' '" + std::string(COHANDLE_EXE) + "' schema");
  ASSERT_EQ(with.exit_code, 0) << with.err;
  const nlohmann::json s = nlohmann::json::parse(with.out);
  const nlohmann::json* stage = nullptr;
  for (const auto& variant : s["properties"]["stages"]["properties"]["segment"]["oneOf"]) {
    if (variant["properties"]["plugin"]["const"] == "test-segmenter") stage = &variant;
  }
  ASSERT_NE(stage, nullptr) << "no test-segmenter variant in the segment stage";
  const nlohmann::json& params = (*stage)["properties"]["params"];
  EXPECT_EQ(params["additionalProperties"], false);
  EXPECT_EQ(params["properties"]["weight"]["type"], "number");
  EXPECT_EQ(params["properties"]["weight"]["maximum"], 1.0);
  EXPECT_EQ(params["properties"]["mode"]["enum"], (nlohmann::json{"fast", "exact"}));
}

TEST(Cli, plugin_that_throws_is_a_plugin_failure_with_no_output) {
  TempDir dir;
  write_file(dir / "p.yaml",
             "version: 1\ncollection: { generate: cars, count: 2 }\n"
             "stages:\n  segment: { plugin: test-segmenter, params: { fail_in_segment: true } }\n");
  std::string plugin_path = std::string(COHANDLE_TEST_PLUGIN_DIR) + "/good";
  auto r = run_cohandle("--plugin-path '" + plugin_path + "' run '" + (dir / "p.yaml") + "' --quiet --out '" +
                        (dir / "out") + "'");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("plugin 'test-good', stage 'test-segmenter': segment failed on purpose"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, broken_libraries_are_listed_and_do_not_stop_the_command) {
  std::string base = COHANDLE_TEST_PLUGIN_DIR;
  std::string paths = "--plugin-path '" + base + "/crash' --plugin-path '" + base + "/abi_major' --plugin-path '" +
                      base + "/missing_symbol' --plugin-path '" + base + "/not_a_plugin'";
  auto list = run_cohandle(paths + " plugins list");
  EXPECT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("SIGSEGV"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("undefined symbol"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("given-labels"), std::string::npos) << list.out;
  TempDir dir;
  write_file(dir / "p.yaml", small_pipeline());
  auto run = run_cohandle(paths + " run '" + (dir / "p.yaml") + "' --quiet --out '" + (dir / "out") + "'");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir / "out/results.json"));
}

TEST(Cli, full_analysis_writes_handle_model_and_abstractions) {
  TempDir dir;
  write_file(dir / "p.yaml",
             "version: 1\ncollection: { generate: cars, count: 6, seed: 2 }\n"
             "stages:\n  segment: { plugin: given-labels }\n  abstract: { plugin: primitive-fit }\n"
             "  cluster: { plugin: constrained-mean-shift }\noutput: { segments: false }\n");
  auto r = run_cohandle("run '" + (dir / "p.yaml") + "' --quiet --out '" + (dir / "out") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json results = nlohmann::json::parse(read_file(dir / "out/results.json"));
  for (const char* key : {"abstract.surfaces", "cluster.clusters", "cluster.accuracy", "cluster.ari", "cluster.seconds",
                          "learn.handles"}) {
    EXPECT_TRUE(results["metrics"].contains(key)) << key;
  }
  std::string handles = read_file(dir / "out/handles.json");
  nlohmann::json model = nlohmann::json::parse(handles);
  EXPECT_FALSE(model["handles"].empty());
  EXPECT_EQ(handles.find("null"), std::string::npos);
  EXPECT_EQ(handles.find("nan"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out/abstractions/car-00.obj"));
  EXPECT_TRUE(fs::exists(dir / "out/co-constrained/car-05.obj"));
  // The resolved pipeline carries the core steps' options.
  EXPECT_NE(read_file(dir / "out/resolved.yaml").find("distance_factor"), std::string::npos);
  auto summary = run_cohandle("inspect-handles '" + (dir / "out") + "'");
  EXPECT_EQ(summary.exit_code, 0) << summary.err;
  EXPECT_NE(summary.out.find("Most significant statistics"), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("cylinder"), std::string::npos) << "wheels are cylinders: " << summary.out;
  // Ten statistics by default, --top N of them when asked (whatever other commands' --top default to).
  const auto statistic_lines = [](const std::string& text) {
    std::size_t n = 0;
    for (std::size_t at = text.find("   rho "); at != std::string::npos; at = text.find("   rho ", at + 1)) ++n;
    return n;
  };
  const std::size_t ranked = model["significant"].size();
  ASSERT_GT(ranked, 3u) << "too few statistics to tell the default apart";
  EXPECT_EQ(statistic_lines(summary.out), std::min<std::size_t>(10, ranked)) << summary.out;
  auto two = run_cohandle("inspect-handles '" + (dir / "out") + "' --top 2");
  EXPECT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(statistic_lines(two.out), 2u) << two.out;
  auto missing = run_cohandle("inspect-handles '" + dir.path().string() + "'");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("handles.json"), std::string::npos);
}

TEST(Cli, stages_need_their_predecessors) {
  TempDir dir;
  write_file(dir / "p.yaml",
             "version: 1\ncollection: { generate: cars, count: 2 }\n"
             "stages:\n  segment: { plugin: given-labels }\n  cluster: { plugin: constrained-mean-shift }\n"
             "  learn: { translation_sd: 0.1 }\n");
  auto r = run_cohandle("validate '" + (dir / "p.yaml") + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("stages.cluster: needs the 'abstract' stage"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stages.learn.translation_sd: unknown parameter (did you mean 'translation_std'?)"),
            std::string::npos)
      << r.err;
}
