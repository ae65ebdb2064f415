#pragma once
// guarded_call: a call into plugin code under the run's fault policy (docs/reliability.md,
// "Plugin faults"): a time limit, and optionally isolation in a child process, so that a plugin
// that hangs or crashes is reported with its name and stage instead of taking the run with it.
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"

namespace cohandle {

struct COHANDLE_EXPORT FaultPolicy {
  /// Run the call in a forked child process that sends its result back as JSON: a crash (a
  /// signal) or a hang loses only that child. Off: the call runs in this process.
  bool isolate = false;
  /// Seconds the call may take; 0: no limit. Isolated, the child is killed at the limit; in
  /// process, the run is ended (the watchdog removes the folders registered with
  /// on_fatal_cleanup, prints the error and exits with code 3), since a running call cannot be
  /// stopped safely in its own process.
  double time_limit_seconds = 0;
  /// The key a user sets to change the limit, named in the error (e.g. "stages.cluster.time_limit").
  std::string time_limit_key;
};

/// Runs `fn` (plugin `plugin`'s stage `stage`; it returns its result as JSON) under `policy`, as
/// call_stage does (InputError and PluginError pass through, other exceptions become PluginError)
/// and returns the result. Throws PluginError naming the plugin and the stage when the call
/// crashes (isolated: the signal, e.g. "crashed with SIGSEGV"), exceeds the time limit
/// (isolated), or its child fails to start. Isolated calls fork: call from the main thread while
/// no worker threads run.
COHANDLE_EXPORT nlohmann::json guarded_call(const std::string& plugin, const std::string& stage,
                                            const FaultPolicy& policy, const std::function<nlohmann::json()>& fn);

/// Runs `fn` in this process under policy.time_limit_seconds (> 0): past the limit a watchdog
/// ends the process as described for FaultPolicy. For calls whose results cannot cross a
/// process boundary (a deformer's prepared session).
COHANDLE_EXPORT void run_with_time_limit(const std::string& plugin, const std::string& stage, const FaultPolicy& policy,
                                         const std::function<void()>& fn);

/// Registers `cleanup` (removing a run's temporary folder), run by a watchdog that ends the
/// process at a time limit; replaces the previous one; an empty function clears it.
COHANDLE_EXPORT void on_fatal_cleanup(std::function<void()> cleanup);

}  // namespace cohandle
