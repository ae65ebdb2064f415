// Sweeps split over shards, and the Slurm scripts of --emit-slurm: their content, and their
// commands run by hand as a shell loop.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scale/compare_runs.h"
#include "support/test_support.h"

namespace fs = std::filesystem;

namespace cohandle {
namespace {

using test::read_file;
using test::run_cohandle;
using test::run_command;
using test::TempDir;
using test::write_file;

const char* kSweep =
    "version: 1\nname: grid\npipeline: q.yaml\ngrid:\n  stages.cluster.params.bandwidth: [0.01, 0.05]\n";

TEST(SweepShards, shards_then_resume_reuse_every_run) {
  TempDir dir;
  write_file(dir / "p.yaml", test::kScalePipeline);
  write_file(dir / "q.yaml", test::kSweepPipeline);
  write_file(dir / "grid.yaml", kSweep);
  for (const char* shard : {"0/2", "1/2"}) {
    auto r = run_cohandle("sweep grid.yaml --out runs --shard " + std::string(shard) + " --quiet --threads 1",
                          dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  }
  EXPECT_TRUE(fs::exists(dir / "runs/shard-0-of-2.json"));
  EXPECT_TRUE(fs::exists(dir / "runs/shard-1-of-2.json"));
  EXPECT_FALSE(fs::exists(dir / "runs/sweep.json"));
  const nlohmann::json shard0 = nlohmann::json::parse(read_file(dir / "runs/shard-0-of-2.json"));
  EXPECT_EQ(shard0.at("counts").at("ok"), 1);  // run 0
  EXPECT_EQ(shard0.at("counts").at("other-shard"), 1);
  // A finished shard does nothing on rerun: its runs are kept.
  auto r = run_cohandle("sweep grid.yaml --out runs --shard 0/2 --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 kept from before"), std::string::npos) << r.out;
  r = run_cohandle("sweep grid.yaml --out runs --resume --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json sweep = nlohmann::json::parse(read_file(dir / "runs/sweep.json"));
  EXPECT_EQ(sweep.at("counts").at("ok"), 2);
  EXPECT_EQ(sweep.at("counts").at("reused"), 2);
}

TEST(Slurm, run_scripts_name_the_array_the_options_and_the_final_job) {
  TempDir dir;
  write_file(dir / "p.yaml", test::kScalePipeline);
  auto r = run_cohandle("run p.yaml --emit-slurm slurm --shards 4 --partition short --time 00:20:00 --array-throttle 2 "
                        "--cache '" + (dir / "cache") + "' --threads 3 --set seed=5",
                        dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("submit with: bash"), std::string::npos) << r.out;
  const std::string array = read_file(dir / "slurm/shards.sbatch");
  const std::string final = read_file(dir / "slurm/final.sbatch");
  const std::string submit = read_file(dir / "slurm/submit.sh");
  EXPECT_EQ(array.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_NE(array.find("#SBATCH --array=0-3%2\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --partition=short\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --time=00:20:00\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --cpus-per-task=3\n"), std::string::npos) << array;
  EXPECT_NE(array.find("--shard \"${shard}/4\""), std::string::npos) << array;
  EXPECT_NE(array.find("'--set' 'seed=5'"), std::string::npos) << array;
  EXPECT_NE(array.find("'--cache' '" + (dir / "cache") + "'"), std::string::npos) << array;
  EXPECT_NE(final.find("'run' '" + (dir / "p.yaml") + "'"), std::string::npos) << final;
  EXPECT_NE(final.find("'--out' '" + (dir / "out/scale") + "'"), std::string::npos) << final;
  EXPECT_NE(final.find("'report' '" + (dir / "out/scale") + "'"), std::string::npos) << final;
  EXPECT_EQ(final.find("--shard"), std::string::npos) << final;
  EXPECT_NE(submit.find("sbatch --parsable --dependency=afterok:\"$array\""), std::string::npos) << submit;
  // The pipeline has an edit: the learn job and the array of task shards come between.
  const std::string learn = read_file(dir / "slurm/learn.sbatch");
  const std::string tasks = read_file(dir / "slurm/tasks.sbatch");
  EXPECT_NE(learn.find("--phase learn"), std::string::npos) << learn;
  EXPECT_EQ(learn.find("--array"), std::string::npos) << learn;
  EXPECT_NE(tasks.find("#SBATCH --array=0-3%2\n"), std::string::npos) << tasks;
  EXPECT_NE(tasks.find("--shard \"${shard}/4\" --phase tasks"), std::string::npos) << tasks;
  const std::size_t at_learn = submit.find("learn.sbatch"), at_tasks = submit.find("tasks.sbatch"),
                    at_final = submit.find("final.sbatch");
  ASSERT_NE(at_learn, std::string::npos) << submit;
  EXPECT_LT(at_learn, at_tasks);
  EXPECT_LT(at_tasks, at_final);
  EXPECT_NE(submit.find("--dependency=afterok:\"$learn\""), std::string::npos) << submit;
  EXPECT_NE(submit.find("--dependency=afterok:\"$tasks\" \"$here/final.sbatch\""), std::string::npos) << submit;
  EXPECT_TRUE(fs::is_directory(dir / "slurm/logs"));
  EXPECT_FALSE(fs::exists(dir / "cache"));  // emitting runs nothing

  r = run_cohandle("run p.yaml --emit-slurm s2 --no-cache", dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--cache DIR"), std::string::npos) << r.err;
  r = run_cohandle("run p.yaml --emit-slurm s3 --time '1 hour' --cache c", dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
}

TEST(Slurm, the_array_commands_run_by_hand_give_the_single_process_outputs) {
  TempDir dir;
  write_file(dir / "p.yaml", test::kScalePipeline);
  auto r = run_cohandle("run p.yaml --emit-slurm slurm --shards 3 --no-report --threads 1 --out final --cache '" +
                            (dir / "cache") + "'",
                        dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "slurm/final.sbatch").find("'report'"), std::string::npos);
  // What Slurm would do: every array task, the learn job, every task shard, then the final job.
  r = run_command("for i in 0 1 2; do SLURM_ARRAY_TASK_ID=$i bash slurm/shards.sbatch || exit 1; done && "
                  "bash slurm/learn.sbatch && "
                  "for i in 0 1 2; do SLURM_ARRAY_TASK_ID=$i bash slurm/tasks.sbatch || exit 1; done && "
                  "bash slurm/final.sbatch",
                  dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(test::count_entries(dir / "cache", "shard"), 3u);
  EXPECT_EQ(test::count_entries(dir / "cache", "deform"), 1u);  // the edit, deformed by its task shard
  r = run_cohandle("run p.yaml --no-cache --out single --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  test::expect_same_outputs(dir / "final", dir / "single");
  // A task run outside Slurm without its id says what is missing.
  r = run_command("bash slurm/shards.sbatch", dir.path().string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("SLURM_ARRAY_TASK_ID"), std::string::npos) << r.err;
}

TEST(Slurm, sweep_scripts_run_by_hand_complete_the_sweep) {
  TempDir dir;
  write_file(dir / "p.yaml", test::kScalePipeline);
  write_file(dir / "q.yaml", test::kSweepPipeline);
  write_file(dir / "grid.yaml", kSweep);
  auto r = run_cohandle("sweep grid.yaml --emit-slurm slurm --out runs --no-report --threads 1", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string array = read_file(dir / "slurm/shards.sbatch");
  EXPECT_NE(array.find("#SBATCH --array=0-1\n"), std::string::npos) << array;  // one task per run
  EXPECT_NE(read_file(dir / "slurm/final.sbatch").find("'--resume'"), std::string::npos);
  r = run_command("for i in 0 1; do SLURM_ARRAY_TASK_ID=$i bash slurm/shards.sbatch || exit 1; done && "
                  "bash slurm/final.sbatch",
                  dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json sweep = nlohmann::json::parse(read_file(dir / "runs/sweep.json"));
  EXPECT_EQ(sweep.at("counts").at("ok"), 2);
  EXPECT_EQ(sweep.at("counts").at("reused"), 2);
}

}  // namespace
}  // namespace cohandle
