#pragma once
// The scale-out parts of `cohandle run` and `cohandle sweep` (docs/cluster.md): shards, MPI
// ranks and Slurm scripts. Private to the command.
#include <string>
#include <vector>

#include "cohandle/pipeline/pipeline.h"
#include "cohandle/pipeline/run_pipeline.h"
#include "cohandle/sweep/run_sweep.h"
#include "cohandle/sweep/sweep.h"

namespace cohandle {
class PluginHost;
}

namespace cohandle::cli {

/// What the Slurm scripts are made of (`--emit-slurm DIR` and its options).
struct SlurmOptions {
  std::string dir;          ///< where shards.sbatch, final.sbatch and submit.sh go
  int shards = 0;           ///< array tasks; 0: 8 for a run, one per run for a sweep
  std::string partition;    ///< #SBATCH --partition (empty: the cluster's default)
  std::string time = "01:00:00";  ///< #SBATCH --time of each task and of the final job
  int throttle = 0;         ///< at most this many array tasks at once (%throttle); 0: no limit
  int threads = 0;          ///< --threads of each task and #SBATCH --cpus-per-task; 0: not set
  bool report = true;       ///< the final job also writes the HTML report
};

/// The command line of one process: executable, then arguments.
using Command = std::vector<std::string>;

/// `text` in single quotes for a POSIX shell (a quote inside becomes '\'').
std::string shell_quote(const std::string& text);

/// Writes DIR/shards.sbatch (a job array: task i runs `shard_command --shard i/N`),
/// DIR/final.sbatch (the `final_steps`, one command a line, run after every task succeeded) and
/// DIR/submit.sh (submits the array, then the final job with --dependency=afterok on it), and
/// DIR/logs/. With `task_phase` (a run whose tasks have per-model work, has_task_phase) also
/// DIR/learn.sbatch (`shard_command --phase learn`, after the array) and DIR/tasks.sbatch (a
/// second array, `--shard i/N --phase tasks`, after the learn job), and the final job waits for
/// that array. `name` names the jobs. Returns the files written. Throws InputError when DIR cannot
/// be written or an option is out of range.
std::vector<std::string> write_slurm_scripts(const SlurmOptions& options, const std::string& name, const Command& shard_command,
                                             const std::vector<Command>& final_steps, int shards, bool task_phase = false);

/// MPI: every rank runs its shard (rank/size) of the per-shape stages into the shared cache of
/// `options` (required). When the pipeline's tasks have per-model work (has_task_phase), rank 0
/// then runs the collection-wide stages into the cache and every rank its shard of the tasks'
/// plans and deformations. Last rank 0, once every rank succeeded, runs the whole pipeline,
/// which finds them cached, and writes the outputs. Returns the exit code (the same on every rank).
/// Throws InputError when the build has no MPI.
int run_mpi(const Pipeline& pipeline, PluginHost& host, RunOptions options, int* argc, char*** argv);

/// MPI for sweeps: rank r runs the sweep's runs r, r + size, ... (SweepOptions shard), then
/// rank 0 runs the sweep with resume, keeping every complete run, and writes sweep.json.
/// Returns the exit code of `cohandle sweep` (0, or 4 when a run failed) on every rank.
int sweep_mpi(const Sweep& sweep, SweepOptions options, int* argc, char*** argv);

/// True when this build has MPI (COHANDLE_WITH_MPI).
bool have_mpi();

/// Threads per process when `threads` is 0 and several ranks share a node: the hardware threads
/// divided by the ranks on this node (OMPI_COMM_WORLD_LOCAL_SIZE, SLURM_NTASKS_PER_NODE), at
/// least 1; else `threads`.
int threads_per_rank(int threads);

}  // namespace cohandle::cli
