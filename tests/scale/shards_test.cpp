// Shard assignment, and `cohandle run --shard i/N`: shards fill the shared cache, a finished shard
// does nothing on rerun, a killed one is completed by its rerun without redoing finished shapes,
// and the final run gives the outputs of a single-process run.
#include <chrono>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/pipeline/shards.h"
#include "scale/compare_runs.h"
#include "support/test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;

namespace cohandle {
namespace {

using test::run_cohandle;
using test::TempDir;
using test::write_file;

TEST(Shards, parse_reads_i_of_n_and_rejects_the_rest) {
  const ShardSpec s = parse_shard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  EXPECT_EQ(parse_shard("0/1").count, 1);
  for (const char* bad : {"5/5", "1/0", "-1/3", "a/3", "3", "/3", "1/", "1/2/3", " 1/2", "99999999999/3"}) {
    EXPECT_THROW(parse_shard(bad), InputError) << bad;
  }
  try {
    parse_shard("3/2");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("0 <= i < N"), std::string::npos) << e.what();
  }
}

TEST(Shards, assignment_balances_sizes_and_is_deterministic) {
  const std::vector<std::size_t> sizes = {10, 1, 7, 3, 3, 8, 2, 9, 4, 5};
  const std::vector<int> a = assign_shards(sizes, 3);
  EXPECT_EQ(a, assign_shards(sizes, 3));
  std::vector<std::size_t> load(3, 0);
  std::vector<int> items(3, 0);
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    ASSERT_GE(a[i], 0);
    ASSERT_LT(a[i], 3);
    load[static_cast<std::size_t>(a[i])] += sizes[i];
    ++items[static_cast<std::size_t>(a[i])];
  }
  // 52 in all: greedy largest-first puts every shard within the largest item of the mean.
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GE(load[k], 52u / 3 - 10u) << k;
    EXPECT_LE(load[k], 52u / 3 + 10u) << k;
    EXPECT_GT(items[k], 0) << k;
  }
  // The largest items go to different shards first.
  EXPECT_NE(a[0], a[7]);
  EXPECT_NE(a[7], a[5]);
  EXPECT_NE(a[0], a[5]);
  // Equal sizes spread evenly; one shard takes everything; more shards than items leaves some empty.
  const std::vector<int> even = assign_shards(std::vector<std::size_t>(8, 5), 4);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(std::count(even.begin(), even.end(), k), 2) << k;
  EXPECT_EQ(assign_shards(sizes, 1), std::vector<int>(sizes.size(), 0));
  const std::vector<int> many = assign_shards({3, 2}, 5);
  EXPECT_EQ(std::set<int>(many.begin(), many.end()).size(), 2u);
  EXPECT_THROW(assign_shards(sizes, 0), InputError);
}

TEST(Shards, shards_then_a_final_run_give_the_single_process_outputs) {
  TempDir dir;
  write_file(dir / "p.yaml", test::kScalePipeline);
  const std::string cache = dir / "cache";
  auto r = run_cohandle("run p.yaml --shard 0/3 --cache '" + cache + "' --threads 2", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("shard 0/3: 2 shapes (2 computed, 0 cached), segmentation computed"), std::string::npos) << r.out;
  // A finished shard does nothing on rerun.
  r = run_cohandle("run p.yaml --shard 0/3 --cache '" + cache + "'", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("shard 0/3: 2 shapes, already complete"), std::string::npos) << r.out;
  for (const char* shard : {"1/3", "2/3"}) {
    r = run_cohandle("run p.yaml --shard " + std::string(shard) + " --cache '" + cache + "' --threads 1", dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("2 computed, 0 cached), segmentation cached"), std::string::npos) << r.out;
  }
  EXPECT_EQ(test::count_entries(cache, "abstract"), 6u);
  EXPECT_EQ(test::count_entries(cache, "shard"), 3u);
  EXPECT_EQ(test::count_entries(cache, "cluster"), 0u);  // shards run no collection-wide stage
  EXPECT_FALSE(fs::exists(dir / "out"));                  // nor write an output folder

  r = run_cohandle("run p.yaml --cache '" + cache + "' --out final --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json results = nlohmann::json::parse(test::read_file(dir / "final/results.json"));
  for (const auto& stage : results.at("stages")) {
    if (stage.at("stage") == "segment" || stage.at("stage") == "abstract") {
      EXPECT_TRUE(stage.at("cached")) << stage.dump();
    }
  }
  r = run_cohandle("run p.yaml --no-cache --out single --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  test::expect_same_outputs(dir / "final", dir / "single");
}

// The number in "(N computed" of a shard's summary line.
std::size_t computed_in(const std::string& line) {
  const std::size_t at = line.find(" edits (");
  if (at == std::string::npos) return 0;
  return static_cast<std::size_t>(std::stoul(line.substr(at + 8)));
}

TEST(Shards, task_shards_deform_their_models_and_the_final_run_loads_every_edit) {
  TempDir dir;
  write_file(dir / "p.yaml", test::kTaskPipeline);
  const std::string cache = dir / "cache";
  auto run = [&](const std::string& args) { return run_cohandle("run p.yaml --cache '" + cache + "' " + args, dir.path().string()); };
  for (const char* shard : {"0/2", "1/2"}) ASSERT_EQ(run("--shard " + std::string(shard)).exit_code, 0);
  // Task shards before the learn job: refused with the fix, or, with --phase tasks alone, asked for a shard.
  auto r = run("--phase tasks");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--shard i/N"), std::string::npos) << r.err;
  r = run("--shard 0/2 --phase learn");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("give no --shard"), std::string::npos) << r.err;
  r = run("--shard 0/2 --phase edits");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("shapes"), std::string::npos) << r.err;

  r = run("--phase learn");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("learn: collection-wide stages computed"), std::string::npos) << r.out;
  EXPECT_EQ(test::count_entries(cache, "learn"), 1u);
  EXPECT_EQ(test::count_entries(cache, "deform"), 0u);  // the learn job runs no task
  // One edit of car-01 and the co-deformation of all six: 7 edits over the two shards' models.
  std::size_t computed = 0;
  for (const char* shard : {"0/2", "1/2"}) {
    r = run("--shard " + std::string(shard) + " --phase tasks --threads 1");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("tasks shard " + std::string(shard) + ": 3 models"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("learned model cached"), std::string::npos) << r.out;
    computed += computed_in(r.out);
    EXPECT_GT(computed_in(r.out), 0u) << r.out;
  }
  EXPECT_EQ(computed, 7u);
  EXPECT_EQ(test::count_entries(cache, "deform"), 7u);
  EXPECT_EQ(test::count_entries(cache, "propagate"), 7u);
  EXPECT_FALSE(fs::exists(dir / "out"));  // shards write no output folder
  // A finished task shard computes nothing on rerun.
  r = run("--shard 1/2 --phase tasks");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(0 computed, "), std::string::npos) << r.out;

  r = run("--out final --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json results = nlohmann::json::parse(test::read_file(dir / "final/results.json"));
  for (const auto& stage : results.at("stages")) {
    if (stage.at("stage") != "collection") {
      EXPECT_TRUE(stage.at("cached")) << stage.dump();
    }
  }
  // Every plan and deformation, the deformers' preparation with them, was done by the shards.
  EXPECT_EQ(results.at("metrics").at("deform.edits"), 7);
  r = run_cohandle("run p.yaml --no-cache --out single --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  test::expect_same_outputs(dir / "final", dir / "single");
}

TEST(Shards, a_shard_needs_a_cache_and_a_valid_spec) {
  TempDir dir;
  write_file(dir / "p.yaml", test::kScalePipeline);
  auto r = run_cohandle("run p.yaml --shard 0/2 --no-cache", dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--cache DIR"), std::string::npos) << r.err;
  r = run_cohandle("run p.yaml --shard 2/2 --cache c", dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--shard 2/2"), std::string::npos) << r.err;
}

// Starts cohandle with `args` in `cwd`; SIGKILL once `ready` holds (polled) or after `limit`.
bool kill_when(const std::vector<std::string>& args, const fs::path& cwd, const std::function<bool()>& ready,
               std::chrono::seconds limit) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(cwd.c_str()) != 0) _exit(126);
    std::vector<char*> argv;
    std::string exe = COHANDLE_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copies = args;
    for (std::string& a : copies) argv.push_back(a.data());
    argv.push_back(nullptr);
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  const auto start = std::chrono::steady_clock::now();
  bool running = true;
  while (std::chrono::steady_clock::now() - start < limit) {
    if (waitpid(pid, nullptr, WNOHANG) != 0) {
      running = false;
      break;
    }
    if (ready()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return running;
}

TEST(Shards, a_killed_shard_keeps_its_finished_shapes_and_its_rerun_does_the_rest) {
  TempDir dir;
  write_file(dir / "p.yaml", test::kScalePipeline);
  const std::string cache = dir / "cache";
  // Killed as soon as its first shape is stored (one thread: the others are still to do).
  const bool killed = kill_when({"run", "p.yaml", "--shard", "0/1", "--cache", cache, "--threads", "1", "--quiet"},
                                dir.path(), [&] { return test::count_entries(cache, "abstract") >= 1; },
                                std::chrono::seconds(60));
  const std::size_t finished = test::count_entries(cache, "abstract");
  EXPECT_EQ(test::count_entries(cache, "shard"), killed ? 0u : 1u);
  // The cache is consistent: every entry there verifies (no warning), and the rerun computes
  // exactly the shapes that were not finished.
  auto r = run_cohandle("run p.yaml --shard 0/1 --cache '" + cache + "' --threads 2", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  if (killed) {
    EXPECT_GE(finished, 1u);
    EXPECT_NE(r.out.find("(" + std::to_string(6 - finished) + " computed, " + std::to_string(finished) + " cached)"),
              std::string::npos)
        << r.out << " finished before the kill: " << finished;
  }
  EXPECT_EQ(test::count_entries(cache, "abstract"), 6u);
  r = run_cohandle("run p.yaml --cache '" + cache + "' --out final --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cohandle("run p.yaml --no-cache --out single --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  test::expect_same_outputs(dir / "final", dir / "single");
}

TEST(Shards, a_killed_task_shard_keeps_its_finished_edits_and_its_rerun_does_the_rest) {
  TempDir dir;
  write_file(dir / "p.yaml", test::kTaskPipeline);
  const std::string cache = dir / "cache";
  auto r = run_cohandle("run p.yaml --phase learn --cache '" + cache + "' --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Killed as soon as its first deformation is stored (7 edits in all, one model at a time).
  const bool killed = kill_when({"run", "p.yaml", "--shard", "0/1", "--phase", "tasks", "--cache", cache, "--threads", "1",
                                 "--quiet"},
                                dir.path(), [&] { return test::count_entries(cache, "deform") >= 1; },
                                std::chrono::seconds(60));
  const std::size_t finished = test::count_entries(cache, "deform");
  r = run_cohandle("run p.yaml --shard 0/1 --phase tasks --cache '" + cache + "'", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  if (killed) {
    EXPECT_GE(finished, 1u);
    EXPECT_NE(r.out.find("7 edits (" + std::to_string(7 - finished) + " computed, " + std::to_string(finished) + " cached)"),
              std::string::npos)
        << r.out << " finished before the kill: " << finished;
  }
  EXPECT_EQ(test::count_entries(cache, "deform"), 7u);
  r = run_cohandle("run p.yaml --cache '" + cache + "' --out final --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cohandle("run p.yaml --no-cache --out single --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The same vertices; the deformer's message tells its session's history (whether car-01's
  // second edit found the first one's factorisation), which the resumed shard does not share.
  test::expect_same_outputs(dir / "final", dir / "single", {"message"});
}

}  // namespace
}  // namespace cohandle
