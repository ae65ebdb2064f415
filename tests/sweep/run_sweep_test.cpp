// End to end: `cohandle sweep` and `cohandle results` on tiny collections (segment stages only,
// 3-4 models), so that each run takes a fraction of a second.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "cohandle/plugin/plugin_host.h"
#include "cohandle/sweep/run_sweep.h"
#include "cohandle/sweep/sweep.h"
#include "support/test_support.h"
#include "support/build_paths.h"

using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;
namespace fs = std::filesystem;

namespace {

const std::string kFixturePlugins = std::string(COHANDLE_TEST_PLUGIN_DIR) + "/good";

// A segment-only pipeline with the fixture segmenter, which throws when fail_in_segment is set
// (a value that validates but makes the stage fail).
const char* kPipeline =
    "version: 1\n"
    "name: p\n"
    "collection: { generate: cars, count: 3, seed: 1 }\n"
    "stages:\n"
    "  segment: { plugin: test-segmenter }\n"
    "output: { segments: false }\n";

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_file(p.string())); }

std::string sweep_command(const std::string& args) { return "--plugin-path '" + kFixturePlugins + "' sweep " + args; }

std::vector<fs::path> run_folders(const fs::path& out) {
  std::vector<fs::path> folders;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.is_directory()) folders.push_back(e.path());
  }
  std::sort(folders.begin(), folders.end());
  return folders;
}

}  // namespace

TEST(RunSweep, runs_every_point_in_its_folder_and_resume_keeps_finished_ones) {
  TempDir dir;
  write_file(dir / "p.yaml", kPipeline);
  write_file(dir / "s.yaml",
             "version: 1\nname: two\npipeline: p.yaml\n"
             "grid:\n  collection.count: [3, 4]\n  stages.segment.params.segment_name: [body, all]\n");
  auto r = run_cohandle(sweep_command("s.yaml --jobs 2"), dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("4 runs, 4 ok, 0 failed"), std::string::npos) << r.out;
  // Progress on stderr: done/total, and the time left once a run has finished.
  EXPECT_NE(r.err.find("/4 runs"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("left"), std::string::npos) << r.err;

  const fs::path out = dir.path() / "runs" / "two";
  nlohmann::json sweep = read_json(out / "sweep.json");
  ASSERT_EQ(sweep["runs"].size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& run = sweep["runs"][i];
    EXPECT_EQ(run["status"], "ok");
    const fs::path folder = out / run["folder"].get<std::string>();
    EXPECT_EQ(run["folder"].get<std::string>().substr(0, 4), "00" + std::to_string(i) + "-");
    ASSERT_TRUE(fs::exists(folder / "results.json")) << folder;
    ASSERT_TRUE(fs::exists(folder / "resolved.yaml")) << folder;
    nlohmann::json point = read_json(folder / "point.json");
    EXPECT_EQ(point["index"], i);
    EXPECT_EQ(point["status"], "ok");
    EXPECT_EQ(point["error"], "");
    EXPECT_GT(point["seconds"].get<double>(), 0.0);
    EXPECT_EQ(point["values"], run["values"]);
    // The run used the point's values.
    nlohmann::json results = read_json(folder / "results.json");
    EXPECT_EQ(results["metrics"]["collection.shapes"], point["values"]["collection.count"]);
    std::string resolved = read_file((folder / "resolved.yaml").string());
    EXPECT_NE(resolved.find(point["values"]["stages.segment.params.segment_name"].get<std::string>()), std::string::npos);
  }
  // Nothing is left under a temporary name.
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_NE(e.path().filename().string().front(), '.') << e.path();
  }

  // --resume keeps the finished runs: a marker in a run folder survives, results are untouched.
  const fs::path first = out / sweep["runs"][0]["folder"].get<std::string>();
  write_file((first / "marker").string(), "x");
  auto mtime = fs::last_write_time(first / "results.json");
  r = run_cohandle(sweep_command("s.yaml --resume"), dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("4 ok (4 kept from before)"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(first / "marker"));
  EXPECT_EQ(fs::last_write_time(first / "results.json"), mtime);
  // Without --resume the runs are redone.
  r = run_cohandle(sweep_command("s.yaml --quiet"), dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_FALSE(fs::exists(first / "marker"));
  EXPECT_TRUE(r.err.empty()) << r.err;

  // results: one row per run, csv parses into a header and 4 rows with the swept values.
  r = run_cohandle("results runs/two --format csv", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> lines;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u) << r.out;
  EXPECT_EQ(lines[0].rfind("run,collection.count,stages.segment.params.segment_name,status,collection.faces,", 0), 0u)
      << lines[0];
  EXPECT_NE(lines[0].find(",seconds.segment,seconds"), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find(",3,body,ok,"), std::string::npos) << lines[1];
  EXPECT_NE(lines[4].find(",4,all,ok,"), std::string::npos) << lines[4];
  // A run's own folder is accepted too.
  r = run_cohandle("results '" + first.string() + "' --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json one = nlohmann::json::parse(r.out);
  ASSERT_EQ(one["runs"].size(), 1u);
  EXPECT_EQ(one["runs"][0]["metrics"], read_json(first / "results.json")["metrics"]);
}

TEST(RunSweep, failed_point_is_recorded_and_the_others_complete) {
  TempDir dir;
  write_file(dir / "p.yaml", kPipeline);
  write_file(dir / "s.yaml",
             "version: 1\nname: f\npipeline: p.yaml\n"
             "grid:\n  stages.segment.params.fail_in_segment: [false, true]\n  collection.count: [3, 4]\n");
  auto r = run_cohandle(sweep_command("s.yaml --out res --jobs 2"), dir.path().string());
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
  EXPECT_NE(r.out.find("4 runs, 2 ok, 2 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("segment failed on purpose"), std::string::npos) << r.out;
  nlohmann::json sweep = read_json(dir.path() / "res" / "sweep.json");
  const std::vector<std::string> expected = {"ok", "ok", "failed", "failed"};
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& run = sweep["runs"][i];
    EXPECT_EQ(run["status"], expected[i]) << run.dump();
    const fs::path folder = dir.path() / "res" / run["folder"].get<std::string>();
    nlohmann::json point = read_json(folder / "point.json");
    EXPECT_EQ(point["status"], expected[i]);
    EXPECT_EQ(fs::exists(folder / "results.json"), expected[i] == "ok");
    if (expected[i] == "failed") {
      EXPECT_NE(point["error"].get<std::string>().find("segment failed on purpose"), std::string::npos) << point.dump();
      EXPECT_EQ(point["exit_code"], 3);  // a plugin failure
      EXPECT_TRUE(fs::exists(folder / "log.txt"));
    }
  }
  // The failed ones show in results, with the error.
  r = run_cohandle("results res --format md", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("| run | stages.segment.params.fail_in_segment | collection.count | status |", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("| failed |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("segment failed on purpose"), std::string::npos) << r.out;

  // --resume reruns only the failed runs.
  const fs::path ok_folder = dir.path() / "res" / sweep["runs"][0]["folder"].get<std::string>();
  write_file((ok_folder / "marker").string(), "x");
  r = run_cohandle(sweep_command("s.yaml --out res --resume --quiet"), dir.path().string());
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_NE(r.out.find("2 ok (2 kept from before), 2 failed"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(ok_folder / "marker"));
}

TEST(RunSweep, fail_fast_starts_nothing_after_a_failure) {
  TempDir dir;
  write_file(dir / "p.yaml", kPipeline);
  write_file(dir / "s.yaml",
             "version: 1\nname: ff\npipeline: p.yaml\n"
             "points:\n"
             "  - { stages.segment.params.fail_in_segment: true }\n"
             "  - { collection.count: 3 }\n"
             "  - { collection.count: 4 }\n");
  auto r = run_cohandle(sweep_command("s.yaml --fail-fast --jobs 1 --quiet"), dir.path().string());
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
  EXPECT_NE(r.out.find("0 ok, 1 failed, 2 not run (--fail-fast)"), std::string::npos) << r.out;
  nlohmann::json sweep = read_json(dir.path() / "runs" / "ff" / "sweep.json");
  EXPECT_EQ(sweep["runs"][0]["status"], "failed");
  EXPECT_EQ(sweep["runs"][1]["status"], "not-run");
  EXPECT_EQ(sweep["runs"][2]["status"], "not-run");
  EXPECT_EQ(run_folders(dir.path() / "runs" / "ff").size(), 1u);
  // The keys come from the listed points, in order.
  EXPECT_EQ(sweep["keys"], nlohmann::json({"stages.segment.params.fail_in_segment", "collection.count"}));
  // --keep-going and --fail-fast exclude each other.
  r = run_cohandle(sweep_command("s.yaml --fail-fast --keep-going"), dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
}

TEST(RunSweep, invalid_sweep_runs_nothing_and_exits_2) {
  TempDir dir;
  write_file(dir / "p.yaml", kPipeline);
  write_file(dir / "s.yaml", "version: 1\nname: bad\npipeline: p.yaml\ngrid:\n  collection.count: [3, -1]\n");
  auto r = run_cohandle(sweep_command("s.yaml"), dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("s.yaml:5:25: error: grid.collection.count[1]: the pipeline rejects this"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "runs"));
  // An output folder that is not a sweep's is refused.
  write_file(dir / "s.yaml", "version: 1\nname: bad\npipeline: p.yaml\ngrid:\n  collection.count: [3]\n");
  write_file(dir / "busy/file.txt", "mine");
  r = run_cohandle(sweep_command("s.yaml --out busy"), dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a sweep's folder"), std::string::npos) << r.err;
  // --dry-run lists the runs and runs none.
  r = run_cohandle(sweep_command("s.yaml --dry-run"), dir.path().string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 points x 1 = 1 runs"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir.path() / "runs"));
}

TEST(RunSweep, a_run_that_crashes_is_a_failed_run) {
  TempDir dir;
  write_file(dir / "p.yaml", kPipeline);
  write_file(dir / "s.yaml",
             "version: 1\nname: crash\npipeline: p.yaml\n"
             "grid:\n  stages.segment.params.segment_name: [whole, crash_me, body]\n");
  // Stands in for cohandle: dies of SIGSEGV when asked for the crash_me segment, else runs it.
  write_file(dir / "cohandle.sh", "#!/bin/sh\ncase \"$*\" in *crash_me*) kill -SEGV $$ ;; esac\nexec '" +
                                      std::string(COHANDLE_EXE) + "' \"$@\"\n");
  fs::permissions(dir.path() / "cohandle.sh", fs::perms::owner_all);
  cohandle::PluginHost::Options host_options;
  host_options.search_path = {kFixturePlugins, COHANDLE_BUILD_PLUGIN_DIR};
  cohandle::PluginHost host(host_options);
  cohandle::Sweep sweep = cohandle::load_sweep(dir / "s.yaml", host);
  cohandle::SweepOptions options;
  options.out_dir = dir / "out";
  options.executable = dir / "cohandle.sh";
  options.plugin_paths = {kFixturePlugins};
  options.jobs = 2;
  options.quiet = true;
  cohandle::SweepSummary summary = cohandle::run_sweep(sweep, options);
  EXPECT_EQ(summary.ok, 2);
  EXPECT_EQ(summary.failed, 1);
  const auto& crashed = summary.sweep["runs"][1];
  EXPECT_EQ(crashed["status"], "failed");
  EXPECT_EQ(crashed["error"].get<std::string>().rfind("crashed: killed by signal 11", 0), 0u) << crashed.dump();
  nlohmann::json point = read_json(dir.path() / "out" / crashed["folder"].get<std::string>() / "point.json");
  EXPECT_EQ(point["exit_code"], 128 + 11);
  EXPECT_NE(cohandle::format_sweep_summary(summary).find(crashed["folder"].get<std::string>() +
                                                          " (stages.segment.params.segment_name=crash_me): crashed"),
            std::string::npos)
      << cohandle::format_sweep_summary(summary);
  EXPECT_TRUE(fs::exists(dir.path() / "out" / summary.sweep["runs"][2]["folder"].get<std::string>() / "results.json"));
}

TEST(RunSweep, repeats_run_on_consecutive_seeds_and_results_group_them) {
  TempDir dir;
  write_file(dir / "p.yaml", kPipeline);
  write_file(dir / "s.yaml", "version: 1\nname: rep\npipeline: p.yaml\nrepeat: 2\ngrid:\n  collection.count: [3, 4]\n");
  auto r = run_cohandle(sweep_command("s.yaml --quiet --jobs 2"), dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  nlohmann::json sweep = read_json(dir.path() / "runs" / "rep" / "sweep.json");
  ASSERT_EQ(sweep["runs"].size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    nlohmann::json results =
        read_json(dir.path() / "runs" / "rep" / sweep["runs"][i]["folder"].get<std::string>() / "results.json");
    EXPECT_EQ(results["seed"], 1 + i % 2);  // the pipeline's seed 1, then 2
  }
  r = run_cohandle("results runs/rep --format json", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["points"].size(), 2u);
  EXPECT_EQ(j["points"][1]["n"], 2);
  EXPECT_EQ(j["points"][1]["values"]["collection.count"], 4);
  EXPECT_EQ(j["points"][1]["figures"]["collection.shapes"]["mean"], 4.0);
  EXPECT_EQ(j["points"][1]["figures"]["collection.shapes"]["std"], 0.0);
  r = run_cohandle("results runs/rep", dir.path().string());
  EXPECT_EQ(r.out.rfind("point  collection.count  n  status", 0), 0u) << r.out;
}

TEST(RunSweep, shipped_clustering_ablation_validates) {
  auto r = run_cohandle("sweep '" + std::string(COHANDLE_SOURCE_DIR) + "/pipelines/ablations/clustering-small.yaml' --dry-run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("12 points x 1 = 12 runs"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("collection.generate=airplanes, stages.cluster.plugin=hausdorff-mean-shift, collection.count=10"),
            std::string::npos)
      << r.out;
}

TEST(RunSweep, a_command_that_cannot_start_fails_every_run_with_the_reason) {
  TempDir dir;
  write_file(dir / "p.yaml", kPipeline);
  write_file(dir / "s.yaml", "version: 1\nname: nostart\npipeline: p.yaml\ngrid:\n  collection.count: [3, 4]\n");
  write_file(dir / "not-executable", "text");
  cohandle::PluginHost::Options host_options;
  host_options.search_path = {kFixturePlugins, COHANDLE_BUILD_PLUGIN_DIR};
  cohandle::PluginHost host(host_options);
  cohandle::SweepOptions options;
  options.out_dir = dir / "out";
  options.executable = dir / "not-executable";
  options.quiet = true;
  cohandle::SweepSummary summary = cohandle::run_sweep(cohandle::load_sweep(dir / "s.yaml", host), options);
  EXPECT_EQ(summary.failed, 2);
  for (const auto& run : summary.sweep["runs"]) {
    EXPECT_EQ(run["error"].get<std::string>().rfind("cannot start " + (dir / "not-executable"), 0), 0u) << run.dump();
  }
}
