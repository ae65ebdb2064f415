#pragma once
// run_in_child: fork, let the child write an answer to a pipe, read it while waiting, with a
// time limit. Internal to the plugin module: the library scan and isolated stage calls use it.
#include <functional>
#include <string>

namespace cohandle::detail {

struct ChildOutcome {
  std::string answer;     ///< every byte the child wrote
  bool timed_out = false;  ///< killed (SIGKILL) at the time limit
  int signal = 0;          ///< the signal that ended the child, 0 when it exited
  int exit_code = 0;       ///< its exit code when it exited
  std::string failure;     ///< non-empty when the child could not be started (pipe, fork)
};

/// Forks. The child runs `child(fd)`, which writes its answer to `fd`, then leaves with
/// _exit(0) (no destructors, no atexit handlers: the parent's state is the parent's); the parent
/// reads the answer while it waits, so a large answer does not block on the pipe, and kills the
/// child with SIGKILL after `timeout_seconds` (<= 0: no limit). fork without exec: call it from a
/// thread that holds no locks while no other thread of the process does (before starting
/// workers, between parallel sections).
ChildOutcome run_in_child(const std::function<void(int fd)>& child, double timeout_seconds);

/// "SIGSEGV", or "signal N" for signals without a name.
std::string signal_name(int signal);

/// Writes all of `bytes` to `fd`, retrying on EINTR and short writes; false on error.
bool write_all(int fd, const std::string& bytes);

}  // namespace cohandle::detail
