// Runs and sweeps killed with SIGKILL at seeded random moments leave nothing half written under
// their final names, and running again (a run, or a sweep with --resume) finishes the job with
// the results an uninterrupted one gives.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/child_process.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

const char* kPipeline =
    "version: 1\nname: crash\ncollection: { generate: cars, count: 5, density: 0.5 }\n"
    "stages:\n  segment: { plugin: given-labels }\n  abstract: { plugin: primitive-fit }\n"
    "  cluster: { plugin: constrained-mean-shift }\n  propagate: { plugin: lp }\n  deform: { plugin: arap }\n"
    "tasks:\n  - edit: { shape: car-01, handle: \"wheel-front-left:radial\", set: { r: \"+10%\" } }\n"
    "output: { segments: true }\n";

// Starts cohandle with `args` in `cwd` and kills it with SIGKILL after `delay`; true when it was
// still running then.
bool start_and_kill(const std::vector<std::string>& args, const fs::path& cwd, std::chrono::milliseconds delay) {
  cohandle::test::ChildSetup setup;
  setup.cwd = cwd;
  return cohandle::test::kill_child_after(cohandle::test::start_cohandle(args, setup), delay);
}

// The metrics of a run, without the ones that measure time.
nlohmann::json figures(const fs::path& run) {
  nlohmann::json m = nlohmann::json::parse(read_file((run / "results.json").string()))["metrics"];
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [k, v] : m.items()) {
    if (k.find("seconds") == std::string::npos) out[k] = v;
  }
  return out;
}

// A folder under its final name is a complete run: results.json and every product it lists.
void expect_complete_or_absent(const fs::path& run) {
  if (!fs::exists(run)) return;
  ASSERT_TRUE(fs::exists(run / "results.json")) << run << " exists without results.json";
  const nlohmann::json results = nlohmann::json::parse(read_file((run / "results.json").string()));
  for (const auto& product : results["products"]) {
    EXPECT_TRUE(fs::exists(run / product.get<std::string>())) << run << " lacks " << product;
  }
}

// Every entry under its final name in a stage cache (<stage>/<xx>/<key>/) is whole: its
// entry.json, written last, is there and names every payload it lists.
void expect_cache_entries_complete(const fs::path& cache) {
  if (!fs::exists(cache)) return;
  for (const auto& stage : fs::directory_iterator(cache)) {
    if (!stage.is_directory()) continue;
    for (const auto& prefix : fs::directory_iterator(stage.path())) {
      if (!prefix.is_directory()) continue;
      for (const auto& entry : fs::directory_iterator(prefix.path())) {
        if (entry.path().filename().string()[0] == '.') continue;  // a writer's temporary folder
        ASSERT_TRUE(fs::exists(entry.path() / "entry.json")) << entry.path() << " is an entry without entry.json";
        const nlohmann::json e = nlohmann::json::parse(read_file((entry.path() / "entry.json").string()));
        for (const auto& payload : e.at("payloads")) {
          EXPECT_TRUE(fs::exists(entry.path() / payload.at("name").get<std::string>())) << entry.path();
        }
      }
    }
  }
}

}  // namespace

TEST(CrashSafety, a_killed_run_leaves_nothing_partial_and_the_next_run_finishes) {
  TempDir dir;
  write_file(dir / "p.yaml", kPipeline);
  const auto t0 = std::chrono::steady_clock::now();
  const auto reference = run_cohandle("run p.yaml --quiet --threads 2 --out ref", dir.path().string());
  const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  // Kill moments spread over the run's own duration, wherever the machine's speed puts it. Later
  // runs read what earlier ones cached and finish sooner (and a loaded machine makes the
  // reference slow): while no kill has landed in a running process, six more attempts kill
  // earlier, the bound halved each time.
  std::mt19937 random(20261212);
  const int full = std::max<int>(2, static_cast<int>(took.count() * 9 / 10));
  int killed_while_running = 0;
  for (int attempt = 0; attempt < 6 || (killed_while_running == 0 && attempt < 12); ++attempt) {
    const int bound = attempt < 6 ? full : std::max(2, full >> (attempt - 5));
    const auto delay = std::chrono::milliseconds(std::uniform_int_distribution<int>(1, bound)(random));
    killed_while_running += start_and_kill(
        {"run", "p.yaml", "--quiet", "--threads", "2", "--out", "out", "--cache", "cache"}, dir.path(), delay);
    expect_complete_or_absent(dir.path() / "out");
    expect_cache_entries_complete(dir.path() / "cache");
  }
  EXPECT_GT(killed_while_running, 0) << "every run finished before its kill: nothing was tested";
  const auto again = run_cohandle("run p.yaml --quiet --threads 2 --out out --cache cache", dir.path().string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(figures(dir.path() / "out"), figures(dir.path() / "ref"));
  // What the killed runs stored is used, and their temporary folders are gone: the next run into
  // the same place removed them.
  EXPECT_EQ(again.err.find("warning"), std::string::npos) << again.err;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename().string().find(".out.tmp-"), std::string::npos) << entry.path();
  }
}

TEST(CrashSafety, a_killed_sweep_resumes_to_the_results_of_an_uninterrupted_one) {
  TempDir dir;
  write_file(dir / "p.yaml", kPipeline);
  write_file(dir / "s.yaml",
             "version: 1\nname: crash\npipeline: p.yaml\ngrid:\n  stages.deform.plugin: [arap, influence]\n"
             "  collection.count: [4, 5]\n");
  const auto t0 = std::chrono::steady_clock::now();
  const auto reference = run_cohandle("sweep s.yaml --out ref --jobs 2 --threads 1", dir.path().string());
  const auto took = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  std::mt19937 random(7);
  std::uniform_int_distribution<int> delay_ms(1, std::max<int>(2, static_cast<int>(took.count() / 3)));
  int killed_while_running = 0;
  for (int attempt = 0; attempt < 4; ++attempt) {
    killed_while_running += start_and_kill({"sweep", "s.yaml", "--out", "out", "--jobs", "2", "--threads", "1", "--resume"},
                                           dir.path(), std::chrono::milliseconds(delay_ms(random)));
    // Give orphans no chance: the sweep's runs die with it.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (!fs::exists(dir.path() / "out")) continue;
    for (const auto& entry : fs::directory_iterator(dir.path() / "out")) {
      const std::string name = entry.path().filename().string();
      if (entry.is_directory() && name[0] != '.' && name != "cache") expect_complete_or_absent(entry.path());
    }
    expect_cache_entries_complete(dir.path() / "out" / "cache");
  }
  EXPECT_GT(killed_while_running, 0) << "every sweep finished before its kill: nothing was tested";
  const auto resumed = run_cohandle("sweep s.yaml --out out --jobs 2 --threads 1 --resume", dir.path().string());
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  for (const auto& entry : fs::directory_iterator(dir.path() / "ref")) {
    if (!entry.is_directory() || entry.path().filename().string()[0] == '.') continue;
    const fs::path mine = dir.path() / "out" / entry.path().filename();
    ASSERT_TRUE(fs::exists(mine / "results.json")) << mine;
    EXPECT_EQ(figures(mine), figures(entry.path())) << mine;
  }
}
