// The cohandle command: plugins, validate, run, serve, sweep, results, report, explain, cache, generate, schema.
//
// Exit codes: 0 success, 2 invalid input, 3 plugin failure, 1 internal error.
#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <pthread.h>
#include <sys/prctl.h>
#include <thread>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "cohandle/cache/cache_maintenance.h"
#include "cohandle/cache/explain_runs.h"
#include "cohandle/cache/stage_cache.h"
#include "cohandle/editor/editor_api.h"
#include "cohandle/editor/editor_model.h"
#include "cohandle/editor/editor_server.h"
#include "cohandle/error.h"
#include "cohandle/evaluate/evaluate_edits.h"
#include "cohandle/generate/generator.h"
#include "cohandle/learn/handle_report.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/pipeline/run_pipeline.h"
#include "cohandle/params/resolve_params.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/plugin/plugin_report.h"
#include "cohandle/report/report.h"
#include "cohandle/sweep/run_sweep.h"
#include "cohandle/sweep/sweep.h"
#include "cohandle/sweep/sweep_results.h"
#include "cohandle/propagate/edit_plan_report.h"
#include "cohandle/version.h"
#include "cohandle/pipeline/shards.h"
#include "scale_out.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitInput = 2;
constexpr int kExitPlugin = 3;
constexpr int kExitSweepFailures = 4;  // a sweep ran, and one or more of its runs failed

struct Settings {
  std::vector<std::string> plugin_paths;
  bool json = false;
  std::string name;
  std::vector<std::string> libraries;
  std::string pipeline;
  std::vector<std::string> overrides;
  std::string out;
  int threads = 0;
  bool quiet = false;
  cohandle::GenerateOptions generate;
  int top = 10;       ///< inspect-handles --top
  int edit_top = 3;   ///< inspect-edit --top (its own: CLI11 sets a default when the option is declared)
  int jobs = 1;
  bool resume = false;
  bool fail_fast = false;
  bool keep_going = false;
  bool dry_run = false;
  std::string format = "table";
  bool per_run = false;
  std::vector<std::string> columns;
  int task = -1;
  int views = 8;
  int report_top = 8;
  std::size_t max_faces = 60000;
  std::string cache;        ///< --cache DIR
  bool no_cache = false;    ///< --no-cache
  std::string other;        ///< explain: the second run
  std::string max_size;     ///< cache prune --max-size
  bool isolate = false;     ///< run/sweep --isolate
  std::string host = "127.0.0.1";  ///< serve --host
  int port = 8080;                 ///< serve --port
  std::string shard;        ///< run/sweep --shard i/N
  std::string phase;        ///< run --phase shapes|learn|tasks
  bool mpi = false;         ///< run/sweep --mpi
  cohandle::cli::SlurmOptions slurm;  ///< run/sweep --emit-slurm DIR and its options
  bool no_report = false;   ///< --emit-slurm: the final job writes no report
};

std::unique_ptr<cohandle::PluginHost> make_host(const Settings& s) {
  cohandle::PluginHost::Options options;
  options.search_path = cohandle::plugin_search_path(s.plugin_paths);
  return std::make_unique<cohandle::PluginHost>(options);
}

void print_warnings(const cohandle::PluginHost& host) {
  for (const std::string& w : host.warnings()) std::cerr << "warning: " << w << "\n";
}

int plugins_list(const Settings& s) {
  auto host = make_host(s);
  if (s.json) {
    nlohmann::json j = {{"plugins", host->plugins()}, {"broken", host->broken()}, {"warnings", host->warnings()}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << cohandle::format_plugin_list(*host);
  }
  return kExitOk;
}

int plugins_inspect(const Settings& s) {
  auto host = make_host(s);
  const cohandle::PluginInfo* plugin = host->find_plugin_by_name(s.name);
  if (plugin == nullptr) {
    // A stage name is accepted too: it is what pipelines name.
    for (cohandle::StageKind k : {cohandle::StageKind::Segment, cohandle::StageKind::Abstract,
                                  cohandle::StageKind::Cluster, cohandle::StageKind::Propagate,
                                  cohandle::StageKind::Deform}) {
      if (!plugin) plugin = host->find_plugin(k, s.name);
    }
  }
  if (plugin == nullptr) {
    std::vector<std::string> names;
    for (const auto& p : host->plugins()) names.push_back(p.name);
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw cohandle::InputError("no plugin named '" + s.name + "'" + cohandle::did_you_mean(s.name, names) +
                               "; installed: " + (known.empty() ? std::string("none") : known) +
                               " (cohandle plugins list shows them all)");
  }
  if (s.json) {
    std::cout << nlohmann::json(*plugin).dump(2) << "\n";
  } else {
    std::cout << cohandle::format_plugin_inspect(*plugin);
  }
  return kExitOk;
}

// Scans exactly the given libraries, as a plugin's build and tests do to see that the host
// accepts it: 0 when all are usable plugins, 3 (with the reasons) when one is not.
int plugins_check(const Settings& s) {
  bool all_ok = true;
  for (const std::string& library : s.libraries) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(library, ec)) {
      throw cohandle::InputError("no library file here; give the path of a built plugin (a .so file)", {library});
    }
    cohandle::PluginHost::Options options;
    options.search_path = {library};
    cohandle::PluginHost host(options);
    for (const cohandle::BrokenLibrary& b : host.broken()) {
      std::cerr << "broken: " << b.library_path << "\n  " << b.reason << "\n";
      all_ok = false;
    }
    for (const cohandle::PluginInfo& p : host.plugins()) {
      std::string stages;
      for (const cohandle::StageInfo& st : p.stages) {
        stages += (stages.empty() ? "" : ", ") + cohandle::to_string(st.kind) + ":" + st.name;
      }
      std::cout << "ok: " << p.library_path << ": plugin " << p.name << " " << p.version << " (plugin ABI "
                << p.abi_major << "." << p.abi_minor << "), stages: " << (stages.empty() ? "none" : stages) << "\n";
    }
  }
  return all_ok ? kExitOk : kExitPlugin;
}

int validate(const Settings& s) {
  auto host = make_host(s);
  print_warnings(*host);
  if (cohandle::is_sweep_file(s.pipeline)) {
    if (!s.overrides.empty()) {
      throw cohandle::InputError(s.pipeline + " is a sweep file: --set applies to pipelines (a sweep sets its runs' keys "
                                 "with its own 'set:' and 'grid:')");
    }
    const cohandle::Sweep sw = cohandle::load_sweep(s.pipeline, *host);
    std::cout << "ok: sweep " << sw.name << ", " << sw.runs.size() << (sw.runs.size() == 1 ? " run" : " runs") << " of "
              << sw.pipeline_file << ", each pipeline valid\n";
    return kExitOk;
  }
  cohandle::load_pipeline(s.pipeline, s.overrides, *host);
  std::cout << "ok\n";
  return kExitOk;
}

// The command and the options every process of a sharded run or sweep shares.
cohandle::cli::Command base_command(const Settings& s, const std::string& executable) {
  cohandle::cli::Command c = {executable};
  for (const std::string& p : s.plugin_paths) {
    c.push_back("--plugin-path");
    c.push_back(std::filesystem::absolute(p).lexically_normal().string());
  }
  return c;
}

void add_run_options(const Settings& s, cohandle::cli::Command* c) {
  if (s.slurm.threads > 0) {
    c->push_back("--threads");
    c->push_back(std::to_string(s.slurm.threads));
  }
  if (s.isolate) c->push_back("--isolate");
  c->push_back("--quiet");
}

// cohandle run ... --emit-slurm DIR: the array of shards and the final run, against the run's cache.
int emit_run_slurm(const Settings& s, const cohandle::Pipeline& pipeline, const cohandle::RunOptions& options,
                   const std::string& executable) {
  if (options.cache_dir.empty()) {
    throw cohandle::InputError("--emit-slurm: the shards hand their results to the final job through the stage "
                               "cache, and this run has none: give --cache DIR on a file system every node shares");
  }
  const std::string pipeline_file = std::filesystem::absolute(s.pipeline).lexically_normal().string();
  const std::string cache = std::filesystem::absolute(options.cache_dir).lexically_normal().string();
  const std::string out =
      std::filesystem::absolute(options.out_dir.empty() ? pipeline.output.dir : options.out_dir).lexically_normal().string();
  cohandle::cli::Command run = base_command(s, executable);
  run.insert(run.end(), {"run", pipeline_file});
  for (const std::string& o : s.overrides) run.insert(run.end(), {"--set", o});
  run.insert(run.end(), {"--cache", cache});
  add_run_options(s, &run);
  cohandle::cli::Command final_run = run;
  final_run.insert(final_run.end(), {"--out", out});
  std::vector<cohandle::cli::Command> steps = {final_run};
  if (!s.no_report) {
    cohandle::cli::Command report = base_command(s, executable);
    report.insert(report.end(), {"report", out});
    steps.push_back(report);
  }
  const int shards = s.slurm.shards > 0 ? s.slurm.shards : 8;
  for (const std::string& f : cohandle::cli::write_slurm_scripts(s.slurm, pipeline.name, run, steps, shards,
                                                                      cohandle::has_task_phase(pipeline))) {
    std::cout << "wrote " << f << "\n";
  }
  std::cout << "submit with: bash " << std::filesystem::absolute(s.slurm.dir).lexically_normal().string() << "/submit.sh\n";
  return kExitOk;
}

int run(const Settings& s, const std::string& executable) {
  auto host = make_host(s);
  print_warnings(*host);
  cohandle::Pipeline pipeline = cohandle::load_pipeline(s.pipeline, s.overrides, *host);
  cohandle::RunOptions options;
  options.out_dir = s.out;
  options.threads = s.threads;
  options.quiet = s.quiet;
  options.cache_dir = cohandle::resolve_cache_folder(s.cache.empty() ? pipeline.output.cache : s.cache, s.no_cache);
  options.isolate = s.isolate;
  if (!s.slurm.dir.empty()) return emit_run_slurm(s, pipeline, options, executable);
  if (s.mpi) return cohandle::cli::run_mpi(pipeline, *host, options, nullptr, nullptr);
  if (!s.shard.empty() || !s.phase.empty()) {
    cohandle::ShardSpec spec = s.shard.empty() ? cohandle::ShardSpec{} : cohandle::parse_shard(s.shard);
    spec.phase = s.phase.empty() ? cohandle::ShardPhase::Shapes : cohandle::parse_shard_phase(s.phase);
    if (spec.phase != cohandle::ShardPhase::Learn && s.shard.empty()) {
      throw cohandle::InputError("--phase " + s.phase + " is the work of one shard: give --shard i/N too");
    }
    const cohandle::ShardSummary shard = cohandle::run_shard(pipeline, *host, options, spec);
    std::cout << cohandle::format_shard_summary(shard) << "\n";
    return kExitOk;
  }
  cohandle::RunSummary summary = cohandle::run_pipeline(pipeline, *host, options);
  std::cout << "results in " << summary.out_dir << "\n";
  return kExitOk;
}

// The interactive editor (docs/editor.md): the analysis once, then the page and its API until
// SIGINT or SIGTERM.
int serve(const Settings& s, const std::string& executable) {
  auto host = make_host(s);
  print_warnings(*host);
  cohandle::Pipeline pipeline = cohandle::load_pipeline(s.pipeline, s.overrides, *host);
  // The page's files first: a missing bundle is said before the analysis runs.
  auto files = cohandle::editor_page_files(cohandle::find_report_bundle(executable));
  cohandle::EditorModelOptions options;
  options.threads = s.threads;
  options.quiet = s.quiet;
  options.cache_dir = cohandle::resolve_cache_folder(s.cache.empty() ? pipeline.output.cache : s.cache, s.no_cache);
  // The signals that end the server are taken by a thread of their own (sigwait), so every
  // thread started from here on, the server's included, has them blocked.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  auto model = cohandle::make_editor_model(pipeline, *host, options);
  cohandle::EditorApiOptions api_options;
  cohandle::EditorApi api(model, std::move(files), api_options);
  cohandle::EditorServerOptions server_options;
  server_options.host = s.host;
  server_options.port = s.port;
  server_options.max_body_bytes = api_options.max_body_bytes;
  cohandle::EditorServer server(api, server_options);
  if (!cohandle::is_loopback_host(s.host)) {
    std::cerr << "warning: --host " << s.host << " is not a loopback address: anyone who can reach it can edit\n";
  }
  const std::string shown = s.host.find(':') != std::string::npos ? "[" + s.host + "]" : s.host;
  std::cout << "serving the editor of " << pipeline.name << " at http://" << shown << ":" << server.port()
            << "/ (Ctrl-C ends it)" << std::endl;
  std::thread waiter([&] {
    int signal = 0;
    sigwait(&stop_signals, &signal);
    server.stop();
  });
  server.run();
  // run() also returns when listening fails: wake the waiter so that it can be joined.
  pthread_kill(waiter.native_handle(), SIGTERM);
  waiter.join();
  return kExitOk;
}

// cohandle evaluate: the pipeline's edits scored against the generator's rebuilds (docs/applications.md).
int evaluate(const Settings& s) {
  auto host = make_host(s);
  print_warnings(*host);
  cohandle::Pipeline pipeline = cohandle::load_pipeline(s.pipeline, s.overrides, *host);
  cohandle::RunOptions options;
  options.out_dir = s.out;
  options.threads = s.threads;
  options.quiet = s.quiet;
  options.cache_dir = cohandle::resolve_cache_folder(s.cache.empty() ? pipeline.output.cache : s.cache, s.no_cache);
  const cohandle::Evaluation e = cohandle::evaluate_pipeline(pipeline, *host, options);
  std::printf("%-12s %-22s %-28s %8s %16s %22s %16s\n", "model", "parameter", "edit", "change", "chamfer_to_truth",
              "chamfer_no_propagation", "chamfer_unedited");
  for (const cohandle::EditScore& x : e.edits) {
    std::printf("%-12s %-22s %-28s %+7.0f%% %16.6f %22.6f %16.6f\n", x.shape.c_str(), x.parameter.c_str(),
                (x.handle + " " + x.dof).c_str(), 100.0 * x.change, x.chamfer_to_truth, x.chamfer_no_propagation,
                x.chamfer_unedited);
  }
  std::printf("%-12s %-22s %-28s %8s %16.6f %22.6f %16.6f\n", "mean", "", "", "", e.chamfer_to_truth, e.chamfer_no_propagation,
              e.chamfer_unedited);
  std::printf("edit.count.%s=%zu\n", e.family.c_str(), e.edits.size());
  std::printf("edit.chamfer_to_truth.%s=%.6f\n", e.family.c_str(), e.chamfer_to_truth);
  std::printf("edit.chamfer_no_propagation.%s=%.6f\n", e.family.c_str(), e.chamfer_no_propagation);
  std::printf("edit.chamfer_unedited.%s=%.6f\n", e.family.c_str(), e.chamfer_unedited);
  std::printf("edit.co_deform.models.%s=%zu\n", e.family.c_str(), e.co_deform.size());
  std::printf("edit.co_deform.chamfer_to_truth.%s=%.6f\n", e.family.c_str(), e.co_deform_chamfer_to_truth);
  std::printf("edit.style_transfer.models.%s=%zu\n", e.family.c_str(), e.style_transfer.size());
  std::printf("edit.style_transfer.chamfer_to_truth.%s=%.6f\n", e.family.c_str(), e.style_chamfer_to_truth);
  std::printf("edit.style_transfer.chamfer_unedited.%s=%.6f\n", e.family.c_str(), e.style_chamfer_unedited);
  std::printf("edit.style_transfer.likelihood.chamfer_to_truth.%s=%.6f\n", e.family.c_str(),
              e.style_likelihood_chamfer_to_truth);
  std::printf("style target (%s) learned in %s\n", e.style.c_str(), e.style_target_run.c_str());
  std::printf("results in %s (evaluate.json)\n", e.out_dir.c_str());
  return kExitOk;
}

// The command itself, which each sweep run is handed to as `cohandle run`.
std::string own_executable(const char* argv0) {
  std::error_code ec;
  std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) return self.string();
  return std::filesystem::absolute(argv0).string();
}

// cohandle sweep FILE --emit-slurm DIR: an array task per shard of the runs, then the sweep with
// --resume (it keeps every complete run and writes sweep.json) and its report.
int emit_sweep_slurm(const Settings& s, const cohandle::Sweep& sw, const cohandle::SweepOptions& options,
                     const std::string& executable) {
  const std::string file = std::filesystem::absolute(s.pipeline).lexically_normal().string();
  const std::string out = std::filesystem::absolute(options.out_dir.empty() ? std::filesystem::current_path() / "runs" / sw.name
                                                                            : std::filesystem::path(options.out_dir))
                              .lexically_normal()
                              .string();
  cohandle::cli::Command shard = base_command(s, executable);
  shard.insert(shard.end(), {"sweep", file, "--out", out, "--jobs", std::to_string(options.jobs)});
  if (options.no_cache) {
    shard.push_back("--no-cache");
  } else if (!options.cache_dir.empty()) {
    shard.insert(shard.end(), {"--cache", std::filesystem::absolute(options.cache_dir).lexically_normal().string()});
  }
  add_run_options(s, &shard);
  cohandle::cli::Command final_sweep = shard;
  final_sweep.push_back("--resume");
  std::vector<cohandle::cli::Command> steps = {final_sweep};
  if (!s.no_report) {
    cohandle::cli::Command report = base_command(s, executable);
    report.insert(report.end(), {"report", out});
    steps.push_back(report);
  }
  const int shards = s.slurm.shards > 0 ? s.slurm.shards : static_cast<int>(std::max<std::size_t>(1, sw.runs.size()));
  for (const std::string& f : cohandle::cli::write_slurm_scripts(s.slurm, sw.name, shard, steps, shards)) {
    std::cout << "wrote " << f << "\n";
  }
  std::cout << "submit with: bash " << std::filesystem::absolute(s.slurm.dir).lexically_normal().string() << "/submit.sh\n";
  return kExitOk;
}

int sweep(const Settings& s, const std::string& executable) {
  auto host = make_host(s);
  print_warnings(*host);
  cohandle::Sweep sw = cohandle::load_sweep(s.pipeline, *host);
  if (s.dry_run) {
    if (s.json) {
      std::cout << cohandle::to_json(sw).dump(2) << "\n";
      return kExitOk;
    }
    std::cout << "sweep " << sw.name << ": " << sw.points << " points x " << sw.repeat << " = " << sw.runs.size()
              << " runs of " << sw.pipeline_file << "; all validate\n";
    for (const cohandle::SweepRun& r : sw.runs) {
      std::cout << "  " << r.folder << "  " << (r.overrides.empty() ? std::string("(no overrides)") : cohandle::describe_overrides(r.overrides))
                << "\n";
    }
    return kExitOk;
  }
  cohandle::SweepOptions options;
  options.out_dir = s.out;
  options.executable = executable;
  options.plugin_paths = s.plugin_paths;
  options.jobs = s.jobs;
  options.threads = s.threads;
  options.resume = s.resume;
  options.fail_fast = s.fail_fast;
  options.quiet = s.quiet;
  options.isolate = s.isolate;
  // The runs share one cache: --cache, else COHANDLE_CACHE_DIR, else <out>/cache.
  if (s.no_cache) {
    options.no_cache = true;
  } else if (!s.cache.empty() && s.cache != "off") {
    options.cache_dir = s.cache;
  } else if (s.cache == "off") {
    options.no_cache = true;
  } else if (const char* env = std::getenv("COHANDLE_CACHE_DIR"); env != nullptr && *env != '\0') {
    options.no_cache = std::string(env) == "off";
    if (!options.no_cache) options.cache_dir = env;
  }
  if (!s.slurm.dir.empty()) return emit_sweep_slurm(s, sw, options, executable);
  if (s.mpi) return cohandle::cli::sweep_mpi(sw, options, nullptr, nullptr);
  if (!s.shard.empty()) {
    const cohandle::ShardSpec shard = cohandle::parse_shard(s.shard);
    options.shard_index = shard.index;
    options.shard_count = shard.count;
  }
  cohandle::SweepSummary summary = cohandle::run_sweep(sw, options);
  std::cout << cohandle::format_sweep_summary(summary);
  return summary.failed > 0 ? kExitSweepFailures : kExitOk;
}

int results(const Settings& s) {
  cohandle::ResultsFormat format = cohandle::results_format_from_string(s.format);
  cohandle::SweepResults r = cohandle::read_sweep_results(s.name);
  cohandle::select_figures(&r, s.columns);
  std::cout << cohandle::format_sweep_results(r, format, s.per_run);
  return kExitOk;
}

int report(const Settings& s, const std::string& executable) {
  cohandle::ReportOptions options;
  options.out_file = s.out;
  options.executable = executable;
  options.top_conditionals = s.report_top;
  options.max_views = s.views;
  options.max_faces = s.max_faces;
  cohandle::ReportSummary summary = cohandle::write_report(s.name, options);
  for (const std::string& note : summary.notes) std::cerr << "note: " << note << "\n";
  std::cout << "wrote " << summary.file << " (" << summary.kind << ", " << summary.runs << " run"
            << (summary.runs == 1 ? "" : "s") << ", " << summary.edits << (summary.edits == 1 ? " edit, " : " edits, ")
            << summary.views << (summary.views == 1 ? " 3D view, " : " 3D views, ")
            << (summary.bytes + 512) / 1024 << " KiB)\n";
  return kExitOk;
}

int explain(const Settings& s) {
  const cohandle::RunComparison c = cohandle::compare_runs(s.name, s.other);
  if (s.json) {
    nlohmann::json j = {{"origins", c.origins}, {"lines", c.lines}, {"same", c.same},
                        {"changed", c.changed}, {"added", c.added}, {"removed", c.removed}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << cohandle::format_run_comparison(c);
  }
  return kExitOk;
}

// The folder `cohandle cache` works on: DIR, else the one `cohandle run` would use.
std::string cache_folder(const Settings& s) {
  const std::string folder = s.name.empty() ? cohandle::resolve_cache_folder("", false) : s.name;
  if (folder.empty() || folder == "off") {
    throw cohandle::InputError("no cache folder: give DIR, or set COHANDLE_CACHE_DIR, XDG_CACHE_HOME or HOME");
  }
  return folder;
}

int cache_info(const Settings& s) {
  const cohandle::CacheUsage usage = cohandle::cache_usage(cache_folder(s));
  if (s.json) {
    nlohmann::json stages = nlohmann::json::object();
    for (const auto& st : usage.stages) stages[st.stage] = {{"entries", st.entries}, {"bytes", st.bytes}};
    std::cout << nlohmann::json({{"folder", usage.folder}, {"entries", usage.entries}, {"bytes", usage.bytes},
                                 {"stages", stages}}).dump(2)
              << "\n";
  } else {
    std::cout << cohandle::format_cache_usage(usage);
  }
  return kExitOk;
}

int cache_clear(const Settings& s) {
  const std::string folder = cache_folder(s);
  const int removed = cohandle::clear_cache(folder);
  std::cout << "removed " << removed << (removed == 1 ? " entry" : " entries") << " from " << folder << "\n";
  return kExitOk;
}

int cache_prune(const Settings& s) {
  const std::string folder = cache_folder(s);
  const cohandle::PruneSummary p = cohandle::prune_cache(folder, cohandle::parse_size(s.max_size));
  std::cout << "removed " << p.removed << (p.removed == 1 ? " entry" : " entries") << " (" << p.removed_bytes
            << " bytes, least recently used first); " << p.remaining_bytes << " bytes remain in " << folder << "\n";
  return kExitOk;
}

int generate(const Settings& s) {
  std::string why;
  if (!s.generate.is_valid(&why)) throw cohandle::InputError(why);
  cohandle::Collection c = cohandle::generate_collection(s.generate);
  cohandle::write_generated_collection(c, s.out);
  std::cout << "wrote " << c.shapes.size() << " " << s.generate.family << " models and truth.json to " << s.out << "\n";
  return kExitOk;
}

int inspect_handles(const Settings& s) {
  const std::string file = (std::filesystem::path(s.name) / "handles.json").string();
  std::ifstream in(file);
  if (!in) {
    throw cohandle::InputError("no handles.json here; give the output folder of a run whose pipeline has a cluster "
                               "stage (the learn step writes handles.json)", {file});
  }
  nlohmann::json j;
  cohandle::HandleModel model;
  try {
    in >> j;
    model = j.get<cohandle::HandleModel>();
  } catch (const nlohmann::json::exception& e) {
    throw cohandle::InputError(std::string("not a handle model: ") + e.what(), {file});
  }
  if (s.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << cohandle::format_handle_summary(model, s.top);
  }
  return kExitOk;
}

// The edit plans of a run (edits/<task>-<shape>/edit_plan.json), in task order.
int inspect_edit(const Settings& s) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(s.name) / "edits";
  std::error_code ec;
  std::vector<std::pair<int, fs::path>> plans;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    const std::size_t dash = name.find('-');
    if (dash == 0 || dash == std::string::npos || name.find_first_not_of("0123456789") != dash) continue;
    if (fs::exists(entry.path() / "edit_plan.json")) plans.emplace_back(std::stoi(name.substr(0, dash)), entry.path() / "edit_plan.json");
  }
  if (plans.empty()) {
    throw cohandle::InputError("no edit plans here; give the output folder of a run whose pipeline has tasks (each "
                               "writes edits/<task>-<shape>/edit_plan.json)", {folder.string()});
  }
  std::sort(plans.begin(), plans.end());
  bool shown = false;
  nlohmann::json all = nlohmann::json::array();
  for (const auto& [index, file] : plans) {
    if (s.task >= 0 && index != s.task) continue;
    std::ifstream in(file);
    nlohmann::json j;
    cohandle::EditPlan plan;
    try {
      in >> j;
      plan = j.get<cohandle::EditPlan>();
    } catch (const nlohmann::json::exception& e) {
      throw cohandle::InputError(std::string("not an edit plan: ") + e.what(), {file.string()});
    }
    if (s.json) {
      all.push_back(j);
    } else {
      std::cout << (shown ? "\n" : "") << cohandle::format_edit_plan(plan, s.edit_top);
    }
    shown = true;
  }
  if (!shown) {
    throw cohandle::InputError("no edit plan of task " + std::to_string(s.task) + " here; the run has " +
                               std::to_string(plans.size()) + " (tasks " + std::to_string(plans.front().first) + " to " +
                               std::to_string(plans.back().first) + ")", {folder.string()});
  }
  if (s.json) std::cout << all.dump(2) << "\n";
  return kExitOk;
}

int schema(const Settings& s) {
  auto host = make_host(s);
  std::cout << cohandle::pipeline_json_schema(*host).dump(2) << "\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // A run started by a sweep dies with the sweep (SIGKILL included), and does not start when the
  // sweep is already gone.
  if (const char* parent = std::getenv("COHANDLE_PARENT_PID")) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (std::to_string(::getppid()) != parent) {
      std::fprintf(stderr, "error: the sweep that started this run (pid %s) has ended; not starting\n", parent);
      return kExitInternal;
    }
  }
  CLI::App app{"cohandle: learn co-constrained deformation handles from a collection of 3D models, and deform "
               "models through them.\nExit codes: 0 success, 2 invalid input, 3 plugin failure, 1 internal error."};
  app.require_subcommand(0, 1);
  Settings s;
  bool show_version = false;
  app.add_flag("--version", show_version, "print the version and the plugin ABI, then exit");
  app.add_option("--plugin-path", s.plugin_paths,
                 "folder or library to search for plugins first (repeatable; then COHANDLE_PLUGIN_PATH, then the "
                 "build and install plugin folders)");

  CLI::App* plugins = app.add_subcommand("plugins", "list and inspect the installed plugins");
  plugins->require_subcommand(1);
  CLI::App* list = plugins->add_subcommand("list", "list plugins, their stages, and libraries that failed to load");
  list->add_flag("--json", s.json, "print JSON instead of a table");
  CLI::App* inspect = plugins->add_subcommand("inspect", "show a plugin's library, version, ABI, stages and parameters");
  inspect->add_option("NAME", s.name, "plugin or stage name")->required();
  inspect->add_flag("--json", s.json, "print JSON instead of tables");
  CLI::App* check = plugins->add_subcommand(
      "check", "load the given plugin libraries as the host would and report whether they are usable (exit 3 if not)");
  check->add_option("LIBRARY", s.libraries, "plugin library files (.so)")->required();

  auto add_pipeline_options = [&s](CLI::App* cmd) {
    cmd->add_option("PIPELINE", s.pipeline, "pipeline YAML file")->required();
    cmd->add_option("--set", s.overrides, "override a key: --set stages.segment.plugin=given-labels (repeatable)");
  };
  CLI::App* validate_cmd = app.add_subcommand("validate", "check a pipeline (or a sweep file and each of its runs) without running it; prints ok or the errors");
  add_pipeline_options(validate_cmd);
  CLI::App* run_cmd = app.add_subcommand("run", "run a pipeline and write its results");
  add_pipeline_options(run_cmd);
  run_cmd->add_option("--out", s.out, "output folder (default: output.dir of the pipeline, else out/<name>)");
  run_cmd->add_option("--threads", s.threads, "worker threads (default: all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  run_cmd->add_flag("--quiet", s.quiet, "no progress output");
  run_cmd->add_flag("--isolate", s.isolate,
                    "run each plugin call in a child process: a crash or a stage past its time_limit is reported "
                    "and loses only that process (docs/reliability.md)");
  auto add_cache_options = [&s](CLI::App* cmd, const std::string& default_text) {
    CLI::Option* cache = cmd->add_option("--cache", s.cache, "stage cache folder (docs/cache.md; default: " + default_text + ")");
    cmd->add_flag("--no-cache", s.no_cache, "compute every stage; read and write no cache")->excludes(cache);
  };
  add_cache_options(run_cmd, "output.cache of the pipeline, else COHANDLE_CACHE_DIR, else $XDG_CACHE_HOME/cohandle, "
                             "else ~/.cache/cohandle; off: none");
  // Scale-out (docs/cluster.md): shards, MPI ranks, Slurm scripts.
  auto add_scale_options = [&s](CLI::App* cmd, const std::string& what, const std::string& default_shards) {
    CLI::Option* shard = cmd->add_option("--shard", s.shard, "run only shard i of N (0 <= i < N) of " + what +
                                                                 " into the shared cache; rerunning a finished shard does nothing");
    CLI::Option* mpi = cmd->add_flag("--mpi", s.mpi, "under mpirun: each rank runs its shard of " + what +
                                                         ", then rank 0 the rest (needs a cache every rank shares)");
    CLI::Option* emit = cmd->add_option("--emit-slurm", s.slurm.dir,
                                        "write DIR/shards.sbatch (a job array of shards), DIR/final.sbatch (the rest and "
                                        "the report, after every shard) and DIR/submit.sh instead of running");
    shard->excludes(mpi);
    emit->excludes(shard)->excludes(mpi);
    cmd->add_option("--shards", s.slurm.shards, "with --emit-slurm: array tasks (default: " + default_shards + ")")
        ->check(CLI::Range(1, 100000));
    cmd->add_option("--partition", s.slurm.partition, "with --emit-slurm: the Slurm partition (default: the cluster's)");
    cmd->add_option("--time", s.slurm.time, "with --emit-slurm: time limit of each task and of the final job")
        ->default_val("01:00:00");
    cmd->add_option("--array-throttle", s.slurm.throttle, "with --emit-slurm: at most this many tasks at once (0: no limit)")
        ->check(CLI::Range(0, 100000));
    cmd->add_flag("--no-report", s.no_report, "with --emit-slurm: the final job writes no HTML report");
  };
  add_scale_options(run_cmd, "the per-shape stages", "8");
  run_cmd
      ->add_option("--phase", s.phase,
                   "with --shard: shapes (the per-shape stages, the default), tasks (the tasks' plans and deformations "
                   "of the shard's models); learn: the collection-wide stages into the cache, one process")
      ->excludes("--mpi")
      ->excludes("--emit-slurm");

  CLI::App* serve_cmd = app.add_subcommand(
      "serve", "run a pipeline's analysis, then serve the interactive editor: a web page and its JSON API "
               "(docs/editor.md)");
  add_pipeline_options(serve_cmd);
  serve_cmd->add_option("--port", s.port, "port to listen on; 0: pick a free one (printed)")
      ->default_val(8080)
      ->check(CLI::Range(0, 65535));
  serve_cmd->add_option("--host", s.host, "address to listen on (loopback by default)")->default_val("127.0.0.1");
  serve_cmd->add_option("--threads", s.threads, "analysis threads (default: all cores)")->check(CLI::Range(0, 1024));
  serve_cmd->add_flag("--quiet", s.quiet, "no progress output during the analysis");
  add_cache_options(serve_cmd, "as cohandle run");

  CLI::App* evaluate_cmd = app.add_subcommand(
      "evaluate", "score edits of a generated collection against the generator's rebuilds: Chamfer to truth with "
                  "propagation and without (docs/applications.md)");
  add_pipeline_options(evaluate_cmd);
  evaluate_cmd->add_option("--out", s.out, "output folder of the evaluation run (default: output.dir of the pipeline + -evaluate)");
  evaluate_cmd->add_option("--threads", s.threads, "worker threads (default: all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  evaluate_cmd->add_flag("--quiet", s.quiet, "no progress output");
  add_cache_options(evaluate_cmd, "as for run");

  CLI::App* sweep_cmd = app.add_subcommand(
      "sweep", "run every point of a sweep file (a grid over a pipeline's keys), each in <out>/<index>-<hash>/ "
               "(docs/ablations.md); exit 4 when a run failed");
  sweep_cmd->add_option("SWEEP", s.pipeline, "sweep YAML file")->required();
  sweep_cmd->add_option("--out", s.out, "the sweep's folder (default: runs/<sweep name>)");
  sweep_cmd->add_option("--jobs,-j", s.jobs, "runs at the same time, each a cohandle run process")
      ->check(CLI::Range(1, 1024));
  sweep_cmd->add_option("--threads", s.threads, "threads per run (default: all cores divided by --jobs)")
      ->check(CLI::Range(0, 1024));
  sweep_cmd->add_flag("--resume", s.resume, "keep the runs whose folder holds a complete result of the same pipeline");
  CLI::Option* fail_fast =
      sweep_cmd->add_flag("--fail-fast", s.fail_fast, "start no more runs after one fails (running ones finish)");
  sweep_cmd->add_flag("--keep-going", s.keep_going, "run every point even when some fail (the default)")
      ->excludes(fail_fast);
  sweep_cmd->add_flag("--dry-run", s.dry_run, "validate the sweep and list its runs without running them");
  sweep_cmd->add_flag("--json", s.json, "with --dry-run: print the expanded sweep as JSON");
  sweep_cmd->add_flag("--quiet", s.quiet, "no progress output");
  sweep_cmd->add_flag("--isolate", s.isolate, "pass --isolate to every run (docs/reliability.md)");
  add_cache_options(sweep_cmd, "shared by the runs: COHANDLE_CACHE_DIR, else <out>/cache");
  add_scale_options(sweep_cmd, "the runs (runs i, i + N, ...)", "one per run");

  CLI::App* results_cmd = app.add_subcommand(
      "results", "tabulate a sweep's runs (or one run): swept values, status, metrics, stage timings");
  results_cmd->add_option("DIR", s.name, "a sweep's folder (with sweep.json) or a run's folder (with results.json)")
      ->required();
  results_cmd->add_option("--format", s.format, "table, csv, md or json")->default_val("table");
  results_cmd->add_option("--columns", s.columns,
                          "only the figures matching these globs, e.g. --columns 'cluster.*,seconds' (default: all)")
      ->delimiter(',');
  results_cmd->add_flag("--per-run", s.per_run, "one row per run even when points were repeated over seeds");

  CLI::App* report_cmd = app.add_subcommand(
      "report", "write a self-contained HTML report of a run or a sweep: results table, plots, 3D views of each "
                "edit (docs/report.md)");
  report_cmd->add_option("DIR", s.name, "a run's folder (with results.json) or a sweep's folder (with sweep.json)")
      ->required();
  report_cmd->add_option("--out", s.out, "the HTML file to write (default: DIR/report.html)");
  report_cmd->add_option("--top", s.report_top, "conditionals to draw, the strongest first")->default_val(8)->check(CLI::Range(0, 1000));
  report_cmd->add_option("--views", s.views, "deformed edits to show in 3D (in task order, each run's within a task)")
      ->default_val(8)
      ->check(CLI::Range(0, 1000));
  report_cmd->add_option("--max-faces", s.max_faces, "faces per mesh in the page; larger meshes are decimated")
      ->default_val(60000)
      ->check(CLI::Range(100, 10000000));

  CLI::App* generate_cmd = app.add_subcommand("generate", "make a collection of a built-in family, with ground truth");
  generate_cmd->add_option("FAMILY", s.generate.family, "family: " + [] {
    std::string names;
    for (const auto& n : cohandle::family_names()) names += (names.empty() ? "" : ", ") + n;
    return names;
  }())->required();
  generate_cmd->add_option("--count", s.generate.count, "number of models")->default_val(10);
  generate_cmd->add_option("--seed", s.generate.seed, "random seed; same seed, same bytes")->default_val(1);
  generate_cmd->add_option("--density", s.generate.density, "tessellation multiplier (1: about 2k vertices a model)")
      ->default_val(1.0);
  generate_cmd->add_option("--threads", s.generate.threads, "worker threads (default: all cores)");
  generate_cmd->add_option("--out", s.out, "output folder (must not exist or be empty)")->required();

  CLI::App* inspect_handles_cmd =
      app.add_subcommand("inspect-handles", "summarise the handle model a run learned (its handles.json)");
  inspect_handles_cmd->add_option("RUN_DIR", s.name, "output folder of a run")->required();
  inspect_handles_cmd->add_option("--top", s.top, "how many of the strongest conditionals to list")
      ->default_val(10)
      ->check(CLI::Range(0, 100000));
  inspect_handles_cmd->add_flag("--json", s.json, "print handles.json itself");

  CLI::App* inspect_edit_cmd =
      app.add_subcommand("inspect-edit", "summarise the edit plans a run wrote (edits/*/edit_plan.json)");
  inspect_edit_cmd->add_option("RUN_DIR", s.name, "output folder of a run with tasks")->required();
  inspect_edit_cmd->add_option("--task", s.task, "only the plan of this task index")->check(CLI::Range(0, 1000000));
  inspect_edit_cmd->add_option("--top", s.edit_top, "how many statistics to list per value, and violations")
      ->default_val(3)
      ->check(CLI::Range(0, 100000));
  inspect_edit_cmd->add_flag("--json", s.json, "print the plans' JSON (a list)");

  CLI::App* explain_cmd = app.add_subcommand(
      "explain", "say which stages' cache keys differ between two runs and why (their keys.json; docs/cache.md)");
  explain_cmd->add_option("RUN_A", s.name, "output folder of a run")->required();
  explain_cmd->add_option("RUN_B", s.other, "output folder of another run")->required();
  explain_cmd->add_flag("--json", s.json, "print JSON");

  CLI::App* cache_cmd = app.add_subcommand("cache", "inspect, clear or prune a stage cache (docs/cache.md)");
  cache_cmd->require_subcommand(1);
  const std::string cache_dir_help = "the cache folder (default: the one cohandle run uses)";
  CLI::App* cache_info_cmd = cache_cmd->add_subcommand("info", "entries and bytes per stage");
  cache_info_cmd->add_option("DIR", s.name, cache_dir_help);
  cache_info_cmd->add_flag("--json", s.json, "print JSON");
  CLI::App* cache_clear_cmd = cache_cmd->add_subcommand("clear", "remove every entry");
  cache_clear_cmd->add_option("DIR", s.name, cache_dir_help);
  CLI::App* cache_prune_cmd =
      cache_cmd->add_subcommand("prune", "remove the least recently used entries until the cache fits a size");
  cache_prune_cmd->add_option("DIR", s.name, cache_dir_help);
  cache_prune_cmd->add_option("--max-size", s.max_size, "largest size to keep, e.g. 500M, 2G (powers of 1024)")->required();

  CLI::App* schema_cmd = app.add_subcommand("schema", "print the JSON Schema of pipeline files, with every plugin's parameters");

  // A first word that is neither an option nor a command is a misspelt command: say so, rather
  // than the parser's "arguments were not expected".
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> commands;
    for (const CLI::App* sub : app.get_subcommands({})) commands.push_back(sub->get_name());
    if (std::find(commands.begin(), commands.end(), argv[1]) == commands.end()) {
      std::string list;
      for (const std::string& c : commands) list += (list.empty() ? "" : ", ") + c;
      std::cerr << "error: unknown command '" << argv[1] << "'" << cohandle::did_you_mean(argv[1], commands)
                << "; commands: " << list << " (cohandle --help)\n";
      return kExitInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // A command group without its subcommand: name them (CLI11 says only "A subcommand is required").
    for (CLI::App* group : {plugins, cache_cmd}) {
      if (!group->parsed() || !group->get_subcommands().empty() || dynamic_cast<const CLI::RequiredError*>(&e) == nullptr) {
        continue;
      }
      std::vector<std::string> names;
      for (const CLI::App* sub : group->get_subcommands([](CLI::App*) { return true; })) names.push_back(sub->get_name());
      std::string list;
      for (std::size_t i = 0; i < names.size(); ++i) {
        list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
      }
      const std::vector<std::string> given = group->remaining();
      if (!given.empty()) {
        std::cerr << "error: unknown command 'cohandle " << group->get_name() << " " << given.front() << "'"
                  << cohandle::did_you_mean(given.front(), names) << "; its commands: " << list << " (cohandle "
                  << group->get_name() << " --help)\n";
        return kExitInput;
      }
      std::cerr << "error: cohandle " << group->get_name() << " needs a subcommand: " << list << " (cohandle "
                << group->get_name() << " --help)\n";
      return kExitInput;
    }
    int code = app.exit(e);
    return code == 0 ? kExitOk : kExitInput;
  }

  try {
    if (show_version) {
      std::printf("cohandle %s (plugin ABI %d.%d)\n", cohandle::version().c_str(), COHANDLE_PLUGIN_ABI_MAJOR,
                  COHANDLE_PLUGIN_ABI_MINOR);
      return kExitOk;
    }
    if (list->parsed()) return plugins_list(s);
    if (inspect->parsed()) return plugins_inspect(s);
    if (check->parsed()) return plugins_check(s);
    if (validate_cmd->parsed()) return validate(s);
    if (run_cmd->parsed()) {
      s.slurm.threads = s.threads;
      s.slurm.report = !s.no_report;
      return run(s, own_executable(argv[0]));
    }
    if (serve_cmd->parsed()) return serve(s, own_executable(argv[0]));
    if (evaluate_cmd->parsed()) return evaluate(s);
    if (sweep_cmd->parsed()) {
      s.slurm.threads = s.threads;
      s.slurm.report = !s.no_report;
      return sweep(s, own_executable(argv[0]));
    }
    if (results_cmd->parsed()) return results(s);
    if (report_cmd->parsed()) return report(s, own_executable(argv[0]));
    if (explain_cmd->parsed()) return explain(s);
    if (cache_info_cmd->parsed()) return cache_info(s);
    if (cache_clear_cmd->parsed()) return cache_clear(s);
    if (cache_prune_cmd->parsed()) return cache_prune(s);
    if (generate_cmd->parsed()) return generate(s);
    if (schema_cmd->parsed()) return schema(s);
    if (inspect_handles_cmd->parsed()) return inspect_handles(s);
    if (inspect_edit_cmd->parsed()) return inspect_edit(s);
    std::cout << app.help();
    return kExitOk;
  } catch (const cohandle::InputError& e) {
    std::cerr << e.what() << "\n";
    return kExitInput;
  } catch (const cohandle::PluginError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitPlugin;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}
