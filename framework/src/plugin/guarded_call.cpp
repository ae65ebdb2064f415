#include "cohandle/plugin/guarded_call.h"

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <thread>

#include "child_process.h"
#include "cohandle/error.h"
#include "cohandle/plugin/plugin_host.h"

namespace cohandle {

namespace {

std::mutex cleanup_mutex;
std::function<void()> fatal_cleanup;

std::string seconds_text(double seconds) {
  std::ostringstream out;
  out << seconds;
  return out.str();
}

std::string limit_advice(const FaultPolicy& policy) {
  return policy.time_limit_key.empty() ? std::string() : " (" + policy.time_limit_key + ")";
}

// The child's answer: a tag byte, then the payload.
constexpr char kResult = 'R', kInput = 'I', kPlugin = 'P';

nlohmann::json isolated(const std::string& plugin, const std::string& stage, const FaultPolicy& policy,
                        const std::function<nlohmann::json()>& fn) {
  const detail::ChildOutcome outcome = detail::run_in_child(
      [&](int fd) {
        std::string answer;
        try {
          answer = kResult + call_stage(plugin, stage, fn).dump();
        } catch (const InputError& e) {
          answer = kInput + nlohmann::json{{"message", e.message()},
                                           {"file", e.where().file},
                                           {"line", e.where().line},
                                           {"column", e.where().column},
                                           {"key_path", e.key_path()},
                                           {"what", e.what()}}
                                .dump();
        } catch (const PluginError& e) {
          answer = kPlugin + nlohmann::json{{"plugin", e.plugin()}, {"stage", e.stage()}, {"message", e.message()}}.dump();
        } catch (const std::exception& e) {
          answer = kPlugin + nlohmann::json{{"plugin", plugin}, {"stage", stage}, {"message", e.what()}}.dump();
        }
        if (!detail::write_all(fd, answer)) ::_exit(1);
      },
      policy.time_limit_seconds);
  if (!outcome.failure.empty()) throw PluginError(plugin, stage, "could not start its isolated process: " + outcome.failure);
  if (outcome.timed_out) {
    throw PluginError(plugin, stage,
                      "took longer than its time limit of " + seconds_text(policy.time_limit_seconds) + " s" +
                          limit_advice(policy) + "; its isolated process was stopped");
  }
  if (outcome.signal != 0) {
    throw PluginError(plugin, stage,
                      "crashed with " + detail::signal_name(outcome.signal) +
                          " (isolated: only its child process was lost; the plugin has a bug, report it to its authors)");
  }
  if (outcome.exit_code != 0 || outcome.answer.empty()) {
    throw PluginError(plugin, stage,
                      "its isolated process ended (exit code " + std::to_string(outcome.exit_code) +
                          ") without a result; the plugin may call exit()");
  }
  const char tag = outcome.answer[0];
  nlohmann::json payload;
  try {
    payload = nlohmann::json::parse(outcome.answer.begin() + 1, outcome.answer.end());
  } catch (const nlohmann::json::exception& e) {
    throw PluginError(plugin, stage, std::string("its isolated process sent an unreadable result: ") + e.what());
  }
  if (tag == kInput) {
    throw InputError(payload.at("message").get<std::string>(),
                     {payload.at("file").get<std::string>(), payload.at("line").get<int>(), payload.at("column").get<int>()},
                     payload.at("key_path").get<std::string>());
  }
  if (tag == kPlugin) {
    throw PluginError(payload.at("plugin").get<std::string>(), payload.at("stage").get<std::string>(),
                      payload.at("message").get<std::string>());
  }
  return payload;
}

// Ends the process when the call outlives its limit: it cannot be stopped in its own process.
class Watchdog {
 public:
  Watchdog(const std::string& plugin, const std::string& stage, const FaultPolicy& policy) {
    thread_ = std::thread([this, plugin, stage, policy] {
      std::unique_lock<std::mutex> lock(mutex_);
      const auto limit = std::chrono::duration<double>(policy.time_limit_seconds);
      if (done_cv_.wait_for(lock, limit, [this] { return done_; })) return;
      std::fprintf(stderr,
                   "error: plugin '%s', stage '%s': took longer than its time limit of %s s%s; the run is stopped "
                   "(with --isolate only the stage's process would be)\n",
                   plugin.c_str(), stage.c_str(), seconds_text(policy.time_limit_seconds).c_str(),
                   limit_advice(policy).c_str());
      {
        std::lock_guard<std::mutex> cleanup_lock(cleanup_mutex);
        if (fatal_cleanup) fatal_cleanup();
      }
      std::fflush(stderr);
      ::_exit(3);
    });
  }
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace

void on_fatal_cleanup(std::function<void()> cleanup) {
  std::lock_guard<std::mutex> lock(cleanup_mutex);
  fatal_cleanup = std::move(cleanup);
}

void run_with_time_limit(const std::string& plugin, const std::string& stage, const FaultPolicy& policy,
                         const std::function<void()>& fn) {
  if (policy.time_limit_seconds <= 0) return call_stage(plugin, stage, fn);
  Watchdog watchdog(plugin, stage, policy);
  call_stage(plugin, stage, fn);
}

nlohmann::json guarded_call(const std::string& plugin, const std::string& stage, const FaultPolicy& policy,
                            const std::function<nlohmann::json()>& fn) {
  if (policy.isolate) return isolated(plugin, stage, policy, fn);
  nlohmann::json result;
  run_with_time_limit(plugin, stage, policy, [&] { result = fn(); });
  return result;
}

}  // namespace cohandle
