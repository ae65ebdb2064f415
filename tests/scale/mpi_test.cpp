// `cohandle run --mpi` and `cohandle sweep --mpi` under mpirun with two ranks.
#include <filesystem>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scale/compare_runs.h"
#include "support/test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;

namespace cohandle {
namespace {

using test::read_file;
using test::run_cohandle;
using test::run_command;
using test::TempDir;
using test::write_file;

// mpirun for 2 ranks on this machine, whatever its cores, also as root (containers).
std::string mpirun_prefix() {
#ifdef COHANDLE_MPIEXEC
  std::string p = std::string("'") + COHANDLE_MPIEXEC + "' --oversubscribe -np 2";
  if (geteuid() == 0) p += " --allow-run-as-root";
  return p + " ";
#else
  return "";
#endif
}

const char* kSweep =
    "version: 1\nname: grid\npipeline: q.yaml\ngrid:\n  stages.cluster.params.bandwidth: [0.01, 0.05]\n";

TEST(Mpi, two_ranks_write_the_outputs_of_a_single_process_run) {
#ifndef COHANDLE_MPIEXEC
  GTEST_SKIP() << "built without MPI (COHANDLE_WITH_MPI)";
#endif
  TempDir dir;
  write_file(dir / "p.yaml", test::kScalePipeline);
  auto r = run_command(mpirun_prefix() + "'" + COHANDLE_EXE + "' run p.yaml --mpi --cache '" + (dir / "cache") +
                           "' --out mpi --threads 1",
                       dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("rank 0: shard 0/2: 3 shapes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rank 1: shard 1/2: 3 shapes"), std::string::npos) << r.err;
  EXPECT_EQ(test::count_entries(dir / "cache", "shard"), 2u);
  const nlohmann::json results = nlohmann::json::parse(read_file(dir / "mpi/results.json"));
  for (const auto& stage : results.at("stages")) {
    if (stage.at("stage") == "abstract") {
      EXPECT_TRUE(stage.at("cached")) << stage.dump();
    }
  }
  r = run_cohandle("run p.yaml --no-cache --out single --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  test::expect_same_outputs(dir / "mpi", dir / "single");
}

TEST(Mpi, ranks_share_the_tasks_deformations_by_model) {
#ifndef COHANDLE_MPIEXEC
  GTEST_SKIP() << "built without MPI (COHANDLE_WITH_MPI)";
#endif
  TempDir dir;
  write_file(dir / "p.yaml", test::kTaskPipeline);
  auto r = run_command(mpirun_prefix() + "'" + COHANDLE_EXE + "' run p.yaml --mpi --cache '" + (dir / "cache") +
                           "' --out mpi --threads 1",
                       dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("rank 0: learn: collection-wide stages computed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rank 0: tasks shard 0/2: 3 models"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rank 1: tasks shard 1/2: 3 models"), std::string::npos) << r.err;
  EXPECT_EQ(test::count_entries(dir / "cache", "deform"), 7u);
  const nlohmann::json results = nlohmann::json::parse(read_file(dir / "mpi/results.json"));
  for (const auto& stage : results.at("stages")) {
    if (stage.at("stage") == "deform" || stage.at("stage") == "propagate") {
      EXPECT_TRUE(stage.at("cached")) << stage.dump();
    }
  }
  r = run_cohandle("run p.yaml --no-cache --out single --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  test::expect_same_outputs(dir / "mpi", dir / "single");
}

TEST(Mpi, without_a_cache_the_ranks_cannot_meet) {
#ifndef COHANDLE_MPIEXEC
  GTEST_SKIP() << "built without MPI (COHANDLE_WITH_MPI)";
#endif
  TempDir dir;
  write_file(dir / "p.yaml", test::kScalePipeline);
  auto r = run_cohandle("run p.yaml --mpi --no-cache", dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--cache DIR"), std::string::npos) << r.err;
}

TEST(SweepShards, mpi_ranks_share_the_points) {
#ifndef COHANDLE_MPIEXEC
  GTEST_SKIP() << "built without MPI (COHANDLE_WITH_MPI)";
#endif
  TempDir dir;
  write_file(dir / "p.yaml", test::kScalePipeline);
  write_file(dir / "q.yaml", test::kSweepPipeline);
  write_file(dir / "grid.yaml", kSweep);
  auto r = run_command(mpirun_prefix() + "'" + COHANDLE_EXE + "' sweep grid.yaml --mpi --out runs --threads 1",
                       dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json sweep = nlohmann::json::parse(read_file(dir / "runs/sweep.json"));
  EXPECT_EQ(sweep.at("counts").at("ok"), 2);
  EXPECT_EQ(sweep.at("counts").at("reused"), 2);  // every run was made by a rank's shard
  EXPECT_TRUE(fs::exists(dir / "runs/shard-0-of-2.json"));
  EXPECT_TRUE(fs::exists(dir / "runs/shard-1-of-2.json"));
}

}  // namespace
}  // namespace cohandle
