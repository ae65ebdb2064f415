#include "cohandle/sweep/run_sweep.h"

#include <algorithm>
#include <cerrno>
#include <map>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cohandle/error.h"
#include "cohandle/sweep/sweep_progress.h"

extern char** environ;

namespace fs = std::filesystem;

namespace cohandle {

namespace {

using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxErrorChars = 4000;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Written beside its final name and renamed, so a reader never sees half a file.
void write_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp-" + std::to_string(getpid()));
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.flush();
    if (!out) throw InputError("cannot write (disk full or folder not writable?)", {tmp.string()});
  }
  fs::rename(tmp, path);
}

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

// What a failed run said: its output without warnings, at most the last kMaxErrorChars.
std::string error_text(const std::string& log) {
  std::string kept;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("warning: ", 0) == 0 || line.empty()) continue;
    kept += (kept.empty() ? "" : "\n") + line;
  }
  if (kept.size() > kMaxErrorChars) kept = "..." + kept.substr(kept.size() - kMaxErrorChars);
  return kept;
}

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

// A run's folder may be replaced only when it is empty or one of ours.
bool is_run_folder(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return false;
  return fs::is_empty(folder, ec) || fs::exists(folder / "point.json", ec) || fs::exists(folder / "results.json", ec);
}

void remove_leftovers(const fs::path& out, const std::string& folder) {
  // A run that crashed may leave `cohandle run`'s work folder (.<folder>.tmp-<pid>) behind.
  const std::string prefix = "." + folder + ".tmp-";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(out, ec)) {
    if (entry.path().filename().string().rfind(prefix, 0) == 0) fs::remove_all(entry.path(), ec);
  }
}

struct RunState {
  std::string status = "pending";  ///< pending, running, ok, failed, not-run
  std::string error;
  int exit_code = 0;
  double seconds = 0;
  bool reused = false;
  pid_t pid = -1;
  Clock::time_point start;
  std::string started;
  std::vector<std::string> command;
};

class SweepRunner {
 public:
  SweepRunner(const Sweep& sweep, const SweepOptions& options) : sweep_(sweep), options_(options) {}

  SweepSummary run() {
    check_options();
    out_ = fs::absolute(options_.out_dir.empty() ? fs::current_path() / "runs" / sweep_.name : fs::path(options_.out_dir))
               .lexically_normal();
    check_out_folder();
    fs::create_directories(out_);
    unsigned hw = std::thread::hardware_concurrency();
    threads_ = options_.threads > 0 ? options_.threads : std::max(1, static_cast<int>(hw == 0 ? 1 : hw) / options_.jobs);
    states_.resize(sweep_.runs.size());
    const bool sharded = options_.shard_count > 1;
    if (sharded) {
      for (std::size_t i = 0; i < sweep_.runs.size(); ++i) {
        if (static_cast<int>(i % static_cast<std::size_t>(options_.shard_count)) != options_.shard_index) {
          states_[i].status = "other-shard";
        }
      }
    }
    if (options_.resume || sharded) {
      for (std::size_t i = 0; i < sweep_.runs.size(); ++i) {
        if (states_[i].status == "other-shard") continue;
        const SweepRun& r = sweep_.runs[i];
        if (!has_complete_result((out_ / r.folder).string(), r.pipeline_hash)) continue;
        nlohmann::json point = nlohmann::json::parse(read_text(out_ / r.folder / "point.json"), nullptr, false);
        states_[i].status = "ok";
        states_[i].reused = true;
        states_[i].seconds = point.value("seconds", 0.0);
        states_[i].started = point.value("started", std::string());
      }
    }
    write_sweep_json();

    const auto start = Clock::now();
    SweepProgress progress(static_cast<int>(sweep_.runs.size()), options_.quiet);
    std::size_t next = 0;
    bool stop = false;
    auto launch_more = [&] {
      while (!stop && running_.size() < static_cast<std::size_t>(options_.jobs)) {
        while (next < states_.size() && states_[next].status != "pending") ++next;
        if (next >= states_.size()) break;
        launch(next++);
      }
    };
    for (;;) {
      launch_more();
      bool finished_any = false;
      for (std::size_t k = 0; k < running_.size();) {
        std::size_t i = running_[k];
        int wstatus = 0;
        pid_t got = states_[i].pid < 0 ? -1 : waitpid(states_[i].pid, &wstatus, WNOHANG);
        if (got == 0 || (got < 0 && states_[i].pid >= 0 && errno == EINTR)) {
          ++k;
          continue;
        }
        running_.erase(running_.begin() + static_cast<std::ptrdiff_t>(k));
        finalize(i, states_[i].pid >= 0 && got == states_[i].pid ? wstatus : -1);
        finished_any = true;
        const RunState& st = states_[i];
        const SweepRun& r = sweep_.runs[i];
        char seconds[32];
        std::snprintf(seconds, sizeof seconds, "%.1f", st.seconds);
        std::string line = "sweep: " + r.folder + " " + st.status + " in " + seconds + " s (" + (r.overrides.empty() ? std::string("no overrides") : describe_overrides(r.overrides)) + ")";
        if (st.status == "failed") line += ": " + first_line(st.error);
        progress.message(line);
        if (st.status == "failed" && options_.fail_fast) stop = true;
      }
      if (finished_any) {
        write_sweep_json();
        launch_more();
      }
      bool pending_left = false;
      for (const RunState& st : states_) pending_left = pending_left || st.status == "pending";
      if (running_.empty() && (stop || !pending_left)) break;
      progress.report(status(start), finished_any);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    for (RunState& st : states_) {
      if (st.status == "pending") st.status = "not-run";
    }
    seconds_ = std::chrono::duration<double>(Clock::now() - start).count();
    write_sweep_json();
    progress.finish(status(start));

    SweepSummary summary;
    summary.out_dir = out_.string();
    for (const RunState& st : states_) {
      summary.runs += st.status == "other-shard" ? 0 : 1;
      summary.ok += st.status == "ok" ? 1 : 0;
      summary.reused += st.reused ? 1 : 0;
      summary.failed += st.status == "failed" ? 1 : 0;
      summary.not_run += st.status == "not-run" ? 1 : 0;
    }
    summary.seconds = seconds_;
    summary.sweep = sweep_json();
    return summary;
  }

 private:
  void check_options() const {
    if (options_.shard_count < 1 || options_.shard_index < 0 || options_.shard_index >= options_.shard_count) {
      throw InputError("--shard " + std::to_string(options_.shard_index) + "/" + std::to_string(options_.shard_count) +
                       ": expected i/N with 0 <= i < N");
    }
    if (options_.jobs < 1 || options_.jobs > 1024) {
      throw InputError("--jobs must be in [1, 1024], got " + std::to_string(options_.jobs));
    }
    std::error_code ec;
    if (options_.executable.empty() || !fs::is_regular_file(options_.executable, ec)) {
      throw InputError("the cohandle command that runs each point was not found", {options_.executable});
    }
  }

  void check_out_folder() const {
    std::error_code ec;
    if (fs::exists(out_, ec)) {
      if (!fs::is_directory(out_, ec)) {
        throw InputError("the sweep's output path exists and is not a folder; choose another --out", {out_.string()});
      }
      if (!fs::is_empty(out_, ec) && !fs::exists(out_ / "sweep.json", ec) && !has_shard_status(out_)) {
        throw InputError("the folder exists and is not a sweep's folder (no sweep.json); choose another --out or "
                         "remove it", {out_.string()});
      }
    }
    for (const SweepRun& r : sweep_.runs) {
      const fs::path folder = out_ / r.folder;
      if (fs::exists(folder, ec) && !is_run_folder(folder)) {
        throw InputError("this run's folder exists and holds something else than a run (no point.json or "
                         "results.json); remove it or choose another --out", {folder.string()});
      }
    }
  }

  void launch(std::size_t i) {
    const SweepRun& r = sweep_.runs[i];
    RunState& st = states_[i];
    const fs::path folder = out_ / r.folder;
    std::error_code ec;
    fs::remove_all(folder, ec);  // checked to be a run's folder; a rerun replaces it
    remove_leftovers(out_, r.folder);
    const fs::path log = out_ / ("." + r.folder + ".log");

    std::vector<std::string> args = {options_.executable};
    for (const std::string& p : options_.plugin_paths) {
      args.push_back("--plugin-path");
      args.push_back(p);
    }
    args.insert(args.end(), {"run", sweep_.pipeline_file});
    for (const std::string& a : r.set_arguments()) {
      args.push_back("--set");
      args.push_back(a);
    }
    args.insert(args.end(), {"--out", folder.string(), "--threads", std::to_string(threads_), "--quiet"});
    if (options_.isolate) args.push_back("--isolate");
    if (options_.no_cache) {
      args.push_back("--no-cache");
    } else {
      // One cache for all runs: a point recomputes only the stages its values change.
      const fs::path cache = options_.cache_dir.empty() ? out_ / "cache" : fs::absolute(options_.cache_dir);
      args.insert(args.end(), {"--cache", cache.lexically_normal().string()});
    }
    st.command = args;
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    st.start = Clock::now();
    st.started = utc_now();
    pid_t pid = -1;
    // The run ends with the sweep: killed or crashed, the sweep takes its runs along
    // (COHANDLE_PARENT_PID, see framework/cli/main.cpp), so a --resume never races an orphan.
    std::vector<std::string> environment;
    for (char** e = environ; *e != nullptr; ++e) {
      if (std::strncmp(*e, "COHANDLE_PARENT_PID=", 20) != 0) environment.emplace_back(*e);
    }
    environment.push_back("COHANDLE_PARENT_PID=" + std::to_string(getpid()));
    std::vector<char*> envp;
    for (std::string& e : environment) envp.push_back(e.data());
    envp.push_back(nullptr);
    int rc = posix_spawn(&pid, options_.executable.c_str(), &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      st.pid = -1;
      st.status = "running";
      running_.push_back(i);
      spawn_error_[i] = "cannot start " + options_.executable + ": " + std::strerror(rc);
      return;
    }
    st.pid = pid;
    st.status = "running";
    running_.push_back(i);
  }

  // `wstatus` < 0: the process could not be started or waited for.
  void finalize(std::size_t i, int wstatus) {
    const SweepRun& r = sweep_.runs[i];
    RunState& st = states_[i];
    st.seconds = std::chrono::duration<double>(Clock::now() - st.start).count();
    const fs::path folder = out_ / r.folder;
    const fs::path log = out_ / ("." + r.folder + ".log");
    const std::string log_text = read_text(log);
    std::error_code ec;
    bool ok = false;
    if (wstatus >= 0 && WIFEXITED(wstatus)) {
      st.exit_code = WEXITSTATUS(wstatus);
      ok = st.exit_code == 0 && fs::exists(folder / "results.json", ec);
      if (!ok) {
        st.error = error_text(log_text);
        if (st.error.empty()) st.error = "cohandle run exited with code " + std::to_string(st.exit_code) + " and no message";
      }
    } else if (wstatus >= 0 && WIFSIGNALED(wstatus)) {
      st.exit_code = 128 + WTERMSIG(wstatus);
      st.error = "crashed: killed by signal " + std::to_string(WTERMSIG(wstatus)) + " (" + strsignal(WTERMSIG(wstatus)) + ")";
      std::string said = error_text(log_text);
      if (!said.empty()) st.error += "\n" + said;
    } else {
      st.exit_code = -1;
      auto it = spawn_error_.find(i);
      st.error = it != spawn_error_.end() ? it->second : "could not wait for the run's process";
    }
    st.status = ok ? "ok" : "failed";
    remove_leftovers(out_, r.folder);

    // A failed run gets a folder too, built under a temporary name, for its point.json and log.
    fs::path target = folder;
    if (!ok) {
      target = out_ / ("." + r.folder + ".failed-" + std::to_string(getpid()));
      fs::remove_all(target, ec);
      fs::create_directories(target);
    }
    if (fs::exists(log, ec)) fs::rename(log, target / "log.txt");
    write_atomically(target / "point.json", point_json(i).dump(2) + "\n");
    if (!ok) {
      fs::remove_all(folder, ec);
      fs::rename(target, folder);
    }
  }

  nlohmann::json point_json(std::size_t i) const {
    const SweepRun& r = sweep_.runs[i];
    const RunState& st = states_[i];
    nlohmann::json overrides = nlohmann::json::array();
    for (const auto& [key, value] : r.overrides) overrides.push_back({{"key", key}, {"value", value}});
    return {{"sweep", sweep_.name},
            {"index", r.index},
            {"point", r.point},
            {"repeat", r.repeat},
            {"folder", r.folder},
            {"values", r.values},
            {"overrides", overrides},
            {"seed", r.seed},
            {"pipeline", sweep_.pipeline_file},
            {"pipeline_hash", r.pipeline_hash},
            {"status", st.status},
            {"error", st.error},
            {"exit_code", st.exit_code},
            {"seconds", st.seconds},
            {"started", st.started},
            {"command", st.command}};
  }

  nlohmann::json sweep_json() const {
    nlohmann::json j = to_json(sweep_);
    j["out"] = out_.string();
    j["jobs"] = options_.jobs;
    j["threads"] = threads_;
    j["seconds"] = seconds_;
    nlohmann::json counts = {{"ok", 0}, {"failed", 0}, {"not-run", 0}, {"pending", 0}, {"running", 0}, {"reused", 0}};
    if (options_.shard_count > 1) {
      counts["other-shard"] = 0;
      j["shard"] = {{"index", options_.shard_index}, {"count", options_.shard_count}};
    }
    for (std::size_t i = 0; i < states_.size(); ++i) {
      const RunState& st = states_[i];
      nlohmann::json& run = j["runs"][i];
      run["status"] = st.status;
      run["error"] = st.error;
      run["seconds"] = st.seconds;
      run["reused"] = st.reused;
      counts[st.status] = counts[st.status].get<int>() + 1;
      if (st.reused) counts["reused"] = counts["reused"].get<int>() + 1;
    }
    j["counts"] = counts;
    return j;
  }

  void write_sweep_json() const {
    if (options_.shard_count > 1) {
      const std::string name = "shard-" + std::to_string(options_.shard_index) + "-of-" +
                               std::to_string(options_.shard_count) + ".json";
      write_atomically(out_ / name, sweep_json().dump(2) + "\n");
      return;
    }
    write_atomically(out_ / "sweep.json", sweep_json().dump(2) + "\n");
  }

  // A shard of this sweep has written its status here (shard-<i>-of-<N>.json).
  static bool has_shard_status(const fs::path& folder) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("shard-", 0) == 0 && name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0) return true;
    }
    return false;
  }

  SweepStatus status(Clock::time_point start) const {
    SweepStatus s;
    s.total = static_cast<int>(states_.size());
    std::vector<double> durations, running_elapsed;
    int pending = 0;
    auto now = Clock::now();
    for (std::size_t i = 0; i < states_.size(); ++i) {
      const RunState& st = states_[i];
      if (st.status == "ok" || st.status == "failed") ++s.done;
      if (st.status == "failed") ++s.failed;
      if ((st.status == "ok" || st.status == "failed") && !st.reused) durations.push_back(st.seconds);
      if (st.status == "pending") ++pending;
      if (st.status == "running") {
        s.running.push_back(sweep_.runs[i].folder);
        running_elapsed.push_back(std::chrono::duration<double>(now - st.start).count());
      }
    }
    s.elapsed_seconds = std::chrono::duration<double>(now - start).count();
    s.seconds_left = estimate_seconds_left(durations, pending, running_elapsed, options_.jobs);
    return s;
  }

  const Sweep& sweep_;
  const SweepOptions& options_;
  fs::path out_;
  int threads_ = 1;
  std::vector<RunState> states_;
  std::vector<std::size_t> running_;
  std::map<std::size_t, std::string> spawn_error_;
  double seconds_ = 0;
};

}  // namespace

bool has_complete_result(const std::string& folder, const std::string& pipeline_hash) {
  std::error_code ec;
  const fs::path dir = folder;
  if (!fs::is_regular_file(dir / "results.json", ec) || !fs::is_regular_file(dir / "point.json", ec)) return false;
  nlohmann::json point = nlohmann::json::parse(read_text(dir / "point.json"), nullptr, false);
  if (point.is_discarded() || !point.is_object()) return false;
  nlohmann::json results = nlohmann::json::parse(read_text(dir / "results.json"), nullptr, false);
  if (results.is_discarded() || !results.is_object()) return false;
  return point.value("status", std::string()) == "ok" && point.value("pipeline_hash", std::string()) == pipeline_hash;
}

SweepSummary run_sweep(const Sweep& sweep, const SweepOptions& options) {
  SweepRunner runner(sweep, options);
  return runner.run();
}

std::string format_sweep_summary(const SweepSummary& s) {
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.1f", s.seconds);
  std::string text = "sweep " + s.sweep.value("name", std::string()) + ": " + std::to_string(s.runs) + " runs, " +
                     std::to_string(s.ok) + " ok";
  if (s.reused > 0) text += " (" + std::to_string(s.reused) + " kept from before)";
  text += ", " + std::to_string(s.failed) + " failed";
  if (s.not_run > 0) text += ", " + std::to_string(s.not_run) + " not run (--fail-fast)";
  text += ", " + std::string(seconds) + " s; results in " + s.out_dir + "\n";
  if (s.failed > 0) {
    text += "failed:\n";
    for (const auto& run : s.sweep["runs"]) {
      if (run.value("status", std::string()) != "failed") continue;
      std::vector<Override> overrides;
      for (const auto& o : run["overrides"]) overrides.emplace_back(o["key"].get<std::string>(), o["value"]);
      text += "  " + run["folder"].get<std::string>() + " (" + describe_overrides(overrides) +
              "): " + first_line(run.value("error", std::string())) + "\n";
    }
    text += "(each failed run's point.json and log.txt have the whole message; rerun the failed ones with --resume)\n";
  }
  return text;
}

}  // namespace cohandle
