#include "scale_out.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <thread>

#include <sys/stat.h>

#ifdef COHANDLE_HAVE_MPI
#include <mpi.h>
#endif

#include "cohandle/error.h"
#include "cohandle/pipeline/shards.h"
#include "cohandle/plugin/plugin_host.h"


#if defined(__SANITIZE_ADDRESS__)
#define COHANDLE_LSAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(leak_sanitizer)
#define COHANDLE_LSAN 1
#endif
#endif
#if defined(COHANDLE_HAVE_MPI) && defined(COHANDLE_LSAN)
#include <sanitizer/lsan_interface.h>
#endif

namespace fs = std::filesystem;

namespace cohandle::cli {

namespace {

void write_script(const fs::path& path, const std::string& text) {
  {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.flush();
    if (!out) throw InputError("cannot write the Slurm script (folder not writable?)", {path.string()});
  }
  ::chmod(path.c_str(), 0755);
}

std::string join(const Command& command) {
  std::string line;
  for (const std::string& a : command) line += (line.empty() ? "" : " ") + shell_quote(a);
  return line;
}

std::string sbatch_header(const SlurmOptions& o, const std::string& job, const std::string& log) {
  std::string h = "#!/bin/bash\n";
  h += "#SBATCH --job-name=" + job + "\n";
  if (!o.partition.empty()) h += "#SBATCH --partition=" + o.partition + "\n";
  h += "#SBATCH --time=" + o.time + "\n";
  h += "#SBATCH --ntasks=1\n";
  if (o.threads > 0) h += "#SBATCH --cpus-per-task=" + std::to_string(o.threads) + "\n";
  h += "#SBATCH --output=" + log + "\n";
  return h;
}

// The header of a job array of `shards` tasks.
std::string array_header(const SlurmOptions& o, const std::string& job, const std::string& log, int shards) {
  return sbatch_header(o, job, log) + "#SBATCH --array=0-" + std::to_string(shards - 1) +
         (o.throttle > 0 ? "%" + std::to_string(o.throttle) : "") + "\n";
}

// The lines every script starts its work with: stop at the first error, in the folder of --emit-slurm.
std::string script_preamble() { return "set -euo pipefail\ncd " + shell_quote(fs::current_path().string()) + "\n"; }

// A job name Slurm and a shell both take: letters, digits, - _ . only.
std::string job_name(const std::string& name) {
  std::string out;
  for (char c : name) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return out.empty() ? "cohandle" : out;
}

#ifdef COHANDLE_HAVE_MPI
// Open MPI keeps what MPI_Init allocates (its components, unloaded at MPI_Finalize, and their
// tables) for the life of the process; in a LeakSanitizer build the allocations made inside MPI
// calls on this thread are not checked, those of cohandle's own code still are.
struct InsideMpi {
#ifdef COHANDLE_LSAN
  InsideMpi() { __lsan_disable(); }
  ~InsideMpi() { __lsan_enable(); }
#else
  InsideMpi() {}
  ~InsideMpi() {}
#endif
  InsideMpi(const InsideMpi&) = delete;
  InsideMpi& operator=(const InsideMpi&) = delete;
};

// MPI_Init once; MPI_Finalize when the command ends.
struct MpiSession {
  MpiSession(int* argc, char*** argv) {
    const InsideMpi inside;
    MPI_Init(argc, argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
  }
  ~MpiSession() {
#ifdef COHANDLE_LSAN
    // Open MPI's helper threads allocate too, and what they keep is unloaded with its components
    // at MPI_Finalize, where no suppression can name it: the leak check runs here, while they are
    // loaded, and not again at exit.
    __lsan_do_leak_check();
#endif
    const InsideMpi inside;
    MPI_Finalize();
  }
  // The smallest `value` over the ranks.
  int min_over_ranks(int value) const {
    const InsideMpi inside;
    int out = value;
    MPI_Allreduce(&value, &out, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    return out;
  }
  int broadcast_from_root(int value) const {
    const InsideMpi inside;
    MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return value;
  }
  int rank = 0, size = 1;
};

// One line of a rank on stderr, in a single write: the ranks share the terminal (or the pipe of
// mpirun), and a line written in pieces interleaves with another rank's.
void rank_says(int rank, const std::string& text) {
  const std::string line = "rank " + std::to_string(rank) + ": " + text + "\n";
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fflush(stderr);
}

// The exit code an exception stands for (as the command's main does), with its message printed.
int report_error(int rank) {
  try {
    throw;
  } catch (const InputError& e) {
    rank_says(rank, e.what());
    return 2;
  } catch (const PluginError& e) {
    rank_says(rank, std::string("error: ") + e.what());
    return 3;
  } catch (const std::exception& e) {
    rank_says(rank, std::string("internal error: ") + e.what());
    return 1;
  }
}

// Every rank runs its share. Returns 0 on every rank when every share succeeded; else, on every
// rank, rank 0's exit code (1 when rank 0's share succeeded). `when_a_rank_failed` is what rank 0
// says when one did.
int on_every_rank(const MpiSession& mpi, const std::function<void()>& share, const std::string& when_a_rank_failed) {
  int code = 0;
  try {
    share();
  } catch (...) {
    code = report_error(mpi.rank);
  }
  if (mpi.min_over_ranks(code == 0 ? 1 : 0) == 0) {
    if (mpi.rank == 0 && !when_a_rank_failed.empty()) std::cerr << when_a_rank_failed << "\n";
    return mpi.broadcast_from_root(code != 0 ? code : 1);
  }
  return 0;
}

// Rank 0 runs `work`; every rank returns its exit code.
int on_rank_zero(const MpiSession& mpi, const std::function<int()>& work) {
  int code = 0;
  if (mpi.rank == 0) {
    try {
      code = work();
    } catch (...) {
      code = report_error(0);
    }
  }
  return mpi.broadcast_from_root(code);
}

// An MPI command's two phases: every rank runs its share; when every share succeeded, rank 0
// runs `gather` (which finds the shares' results in the cache or the output folder); every rank
// returns rank 0's exit code.
int share_then_gather(const MpiSession& mpi, const std::function<void()>& share, const std::function<int()>& gather,
                      const std::string& when_a_rank_failed) {
  const int code = on_every_rank(mpi, share, when_a_rank_failed);
  return code != 0 ? code : on_rank_zero(mpi, gather);
}

#else
[[noreturn]] void built_without_mpi() {
  throw InputError("--mpi: this cohandle was built without MPI (configure with -DCOHANDLE_WITH_MPI=ON and the "
                   "libopenmpi-dev package); --shard i/N or --emit-slurm split the work without it");
}
#endif

}  // namespace

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::vector<std::string> write_slurm_scripts(const SlurmOptions& o, const std::string& name, const Command& shard_command,
                                             const std::vector<Command>& final_steps, int shards, bool task_phase) {
  if (shards < 1) throw InputError("--shards must be >= 1, got " + std::to_string(shards));
  if (o.throttle < 0) throw InputError("--array-throttle must be >= 0, got " + std::to_string(o.throttle));
  if (o.time.empty() || o.time.find_first_of(" \t\n'\"") != std::string::npos) {
    throw InputError("--time '" + o.time + "' is not a Slurm time (e.g. 01:30:00 or 2-00:00:00)");
  }
  if (o.partition.find_first_of(" \t\n'\"") != std::string::npos) {
    throw InputError("--partition '" + o.partition + "' is not a partition name");
  }
  const fs::path dir = fs::absolute(o.dir).lexically_normal();
  std::error_code ec;
  fs::create_directories(dir / "logs", ec);
  if (ec) throw InputError("cannot create the Slurm script folder: " + ec.message(), {dir.string()});
  const std::string job = job_name(name);
  const std::string count = std::to_string(shards);

  const std::string task_id = "shard=\"${SLURM_ARRAY_TASK_ID:?run this script with sbatch, or set SLURM_ARRAY_TASK_ID}\"\n";
  std::string array = array_header(o, job + "-shards", (dir / "logs" / "shard-%a.log").string(), shards);
  array += "# One shard of the per-shape work per array task, into the shared stage cache (docs/cluster.md).\n";
  array += "# A task that dies leaves the cache consistent: resubmitting redoes only unfinished shapes.\n";
  array += script_preamble() + task_id;
  array += "exec " + join(shard_command) + " --shard \"${shard}/" + count + "\"\n";

  // With tasks: the collection-wide stages once, then a second array of the tasks' work by model.
  std::string learn = sbatch_header(o, job + "-learn", (dir / "logs" / "learn.log").string());
  learn += "# After every shard: the collection-wide stages (seeds, cluster, learn) once, into the cache.\n";
  learn += script_preamble();
  learn += "exec " + join(shard_command) + " --phase learn\n";
  std::string tasks = array_header(o, job + "-tasks", (dir / "logs" / "tasks-%a.log").string(), shards);
  tasks += "# After the learn job: the tasks' edit plans and deformations (the deformer's preparation\n";
  tasks += "# included) of one shard's models per array task, into the cache. Resubmitting redoes only\n";
  tasks += "# the edits that are not cached.\n";
  tasks += script_preamble() + task_id;
  tasks += "exec " + join(shard_command) + " --shard \"${shard}/" + count + "\" --phase tasks\n";

  std::string final = sbatch_header(o, job + "-final", (dir / "logs" / "final.log").string());
  final += task_phase ? "# After every task shard: the run, which finds every stage and edit cached, and the report.\n"
                      : "# After every shard: the collection-wide stages (everything per shape is cached) and the report.\n";
  final += script_preamble();
  for (const Command& step : final_steps) final += join(step) + "\n";

  std::string submit = "#!/bin/bash\n";
  submit += "# Submits the shards of " + name + " as a job array and the final job after all of them succeed.\n";
  submit += "set -euo pipefail\n";
  submit += "here=\"$(cd \"$(dirname \"$0\")\" && pwd)\"\n";
  submit += "array=\"$(sbatch --parsable \"$here/shards.sbatch\")\"\n";
  submit += "array=\"${array%%;*}\"\n";
  if (task_phase) {
    submit += "learn=\"$(sbatch --parsable --dependency=afterok:\"$array\" \"$here/learn.sbatch\")\"\n";
    submit += "learn=\"${learn%%;*}\"\n";
    submit += "tasks=\"$(sbatch --parsable --dependency=afterok:\"$learn\" \"$here/tasks.sbatch\")\"\n";
    submit += "tasks=\"${tasks%%;*}\"\n";
    submit += "final=\"$(sbatch --parsable --dependency=afterok:\"$tasks\" \"$here/final.sbatch\")\"\n";
    submit += "echo \"submitted shards as job $array (" + count + " tasks), the learn job as $learn, the task shards as "
              "$tasks (" + count + " tasks) and the final job as ${final%%;*}\"\n";
  } else {
    submit += "final=\"$(sbatch --parsable --dependency=afterok:\"$array\" \"$here/final.sbatch\")\"\n";
    submit += "echo \"submitted shards as job $array (" + count + " tasks) and the final job as ${final%%;*}\"\n";
  }

  std::vector<std::string> written;
  write_script(dir / "shards.sbatch", array);
  written.push_back((dir / "shards.sbatch").string());
  if (task_phase) {
    write_script(dir / "learn.sbatch", learn);
    write_script(dir / "tasks.sbatch", tasks);
    written.push_back((dir / "learn.sbatch").string());
    written.push_back((dir / "tasks.sbatch").string());
  }
  write_script(dir / "final.sbatch", final);
  write_script(dir / "submit.sh", submit);
  written.push_back((dir / "final.sbatch").string());
  written.push_back((dir / "submit.sh").string());
  return written;
}

bool have_mpi() {
#ifdef COHANDLE_HAVE_MPI
  return true;
#else
  return false;
#endif
}

int threads_per_rank(int threads) {
  if (threads > 0) return threads;
  int local = 1;
  for (const char* name : {"OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS", "SLURM_NTASKS_PER_NODE"}) {
    if (const char* v = std::getenv(name); v != nullptr && std::atoi(v) > 0) {
      local = std::atoi(v);
      break;
    }
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return std::max(1, static_cast<int>(hw == 0 ? 1 : hw) / local);
}

int run_mpi(const Pipeline& pipeline, PluginHost& host, RunOptions options, int* argc, char*** argv) {
#ifdef COHANDLE_HAVE_MPI
  if (options.cache_dir.empty()) {
    throw InputError("--mpi gathers the ranks' results through the stage cache, and this run has none: give --cache "
                     "DIR, a folder every rank can read and write (docs/cluster.md)");
  }
  MpiSession mpi(argc, argv);
  options.threads = threads_per_rank(options.threads);
  auto shard = [&](ShardPhase phase) {
    const ShardSummary summary = run_shard(pipeline, host, options, ShardSpec{mpi.rank, mpi.size, phase});
    if (!options.quiet) rank_says(mpi.rank, format_shard_summary(summary));
  };
  // Every rank learns whether all shards of a phase finished; a failed one leaves the cache consistent.
  int code = on_every_rank(
      mpi, [&] { shard(ShardPhase::Shapes); },
      "error: a rank failed; the shapes the ranks finished are cached, so running again redoes only the rest");
  if (code != 0) return code;
  if (has_task_phase(pipeline)) {
    // The collection-wide stages once, then the tasks' plans and deformations by model.
    code = on_rank_zero(mpi, [&] {
      const ShardSummary summary = run_shard(pipeline, host, options, ShardSpec{0, 1, ShardPhase::Learn});
      if (!options.quiet) rank_says(0, format_shard_summary(summary));
      return 0;
    });
    if (code != 0) return code;
    code = on_every_rank(
        mpi, [&] { shard(ShardPhase::Tasks); },
        "error: a rank failed; the edits the ranks finished are cached, so running again redoes only the rest");
    if (code != 0) return code;
  }
  return on_rank_zero(mpi, [&] {
    RunSummary summary = run_pipeline(pipeline, host, options);
    std::cout << "results in " << summary.out_dir << "\n";
    return 0;
  });
#else
  (void)pipeline;
  (void)host;
  (void)options;
  (void)argc;
  (void)argv;
  built_without_mpi();
#endif
}

int sweep_mpi(const Sweep& sweep, SweepOptions options, int* argc, char*** argv) {
#ifdef COHANDLE_HAVE_MPI
  MpiSession mpi(argc, argv);
  if (options.threads <= 0) options.threads = std::max(1, threads_per_rank(0) / std::max(1, options.jobs));
  return share_then_gather(
      mpi,
      [&] {
        SweepOptions mine = options;
        mine.shard_index = mpi.rank;
        mine.shard_count = mpi.size;
        mine.quiet = true;
        const SweepSummary summary = run_sweep(sweep, mine);
        if (!options.quiet) {
          rank_says(mpi.rank, std::to_string(summary.runs) + " runs, " + std::to_string(summary.ok) + " ok, " +
                                  std::to_string(summary.failed) + " failed");
        }
      },
      [&] {
        SweepOptions all = options;
        all.resume = true;  // every complete run is kept; runs that failed on a rank are tried again
        const SweepSummary summary = run_sweep(sweep, all);
        std::cout << format_sweep_summary(summary);
        return summary.failed > 0 ? 4 : 0;
      },
      "");
#else
  (void)sweep;
  (void)options;
  (void)argc;
  (void)argv;
  built_without_mpi();
#endif
}

}  // namespace cohandle::cli
