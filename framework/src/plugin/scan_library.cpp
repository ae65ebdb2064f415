#include "scan_library.h"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <thread>

namespace cohandle::detail {

namespace {

// The child answers with one tag byte and a payload, then exits 0.
constexpr char kManifestTag = 'M';
constexpr char kReasonTag = 'E';

// A PluginError about the whole library names the library, which BrokenLibrary already holds.
std::string reason_of(const PluginError& e, const std::string& library) {
  return e.plugin() == library && e.stage().empty() ? e.message() : std::string(e.what());
}

std::string read_in_process(const std::string& library, char* tag) {
  try {
    std::string text = read_plugin_manifest(library).dump();
    *tag = kManifestTag;
    return text;
  } catch (const PluginError& e) {
    *tag = kReasonTag;
    return reason_of(e, library);
  } catch (const std::exception& e) {
    *tag = kReasonTag;
    return std::string("threw while being scanned: ") + e.what();
  } catch (...) {
    *tag = kReasonTag;
    return "threw an unknown exception while being scanned";
  }
}

ScanResult from_answer(char tag, const std::string& payload) {
  ScanResult result;
  if (tag == kReasonTag) {
    result.reason = payload;
    return result;
  }
  try {
    result.plugin = nlohmann::json::parse(payload).get<PluginInfo>();
  } catch (const std::exception& e) {
    result.reason = std::string("sent an unreadable manifest while being scanned: ") + e.what();
  }
  return result;
}

bool write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

[[noreturn]] void run_child(int fd, const std::string& library) {
  // The crash must reach the parent as a signal, not run a handler the parent installed, and
  // must not leave a core file behind.
  for (int sig : {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT}) ::signal(sig, SIG_DFL);
  struct rlimit no_core = {0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);

  char tag = kReasonTag;
  std::string payload = read_in_process(library, &tag);
  bool ok = write_all(fd, &tag, 1) && write_all(fd, payload.data(), payload.size());
  ::close(fd);
  // _exit: the parent's atexit handlers and stdio buffers belong to the parent.
  ::_exit(ok ? 0 : 1);
}

std::string signal_name(int sig) {
  if (const char* abbrev = ::sigabbrev_np(sig)) return std::string("SIG") + abbrev;
  return "signal " + std::to_string(sig);
}

std::string seconds_text(double seconds) {
  std::ostringstream out;
  out << seconds;
  return out.str();
}

}  // namespace

ScanResult scan_library_in_process(const std::string& library) {
  char tag = kReasonTag;
  std::string payload = read_in_process(library, &tag);
  return from_answer(tag, payload);
}

ScanResult scan_library_in_child(const std::string& library, double timeout_seconds) {
  using Clock = std::chrono::steady_clock;
  ScanResult result;
  int fds[2];
  if (::pipe(fds) != 0) {
    result.reason = std::string("could not scan it: pipe failed: ") + std::strerror(errno);
    return result;
  }
  // fork without exec keeps the scan self-contained (no helper executable to find). The child
  // runs only the loader and the manifest code. glibc keeps malloc usable after fork, but any
  // other lock (the loader's, the library registry's) that another host thread holds at that
  // moment stays held in the child, which would show up as a hang: scan before starting workers.
  const pid_t pid = ::fork();
  if (pid < 0) {
    result.reason = std::string("could not scan it: fork failed: ") + std::strerror(errno);
    ::close(fds[0]);
    ::close(fds[1]);
    return result;
  }
  if (pid == 0) {
    ::close(fds[0]);
    run_child(fds[1], library);
  }
  ::close(fds[1]);

  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_seconds));
  auto remaining_ms = [&deadline]() -> int {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    return left > 0 ? static_cast<int>(left) : 0;
  };

  // Read while waiting: a large manifest does not fit the pipe's buffer.
  std::string answer;
  bool timed_out = false;
  for (;;) {
    struct pollfd p = {fds[0], POLLIN, 0};
    int ready = ::poll(&p, 1, remaining_ms());
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {
      timed_out = true;
      break;
    }
    char buffer[4096];
    ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    answer.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);

  int status = 0;
  for (;;) {
    if (timed_out) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      break;
    }
    pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) {
      result.reason = std::string("could not scan it: waitpid failed: ") + std::strerror(errno);
      return result;
    }
    // The answer is complete but the child has not exited yet (or closed its end early).
    if (remaining_ms() == 0) {
      timed_out = true;
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }

  if (timed_out) {
    result.reason = "hung while being scanned (no answer within " + seconds_text(timeout_seconds) + " s; killed)";
  } else if (WIFSIGNALED(status)) {
    result.reason = "crashed with " + signal_name(WTERMSIG(status)) + " while being scanned";
  } else if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
    result.reason = "exited with status " + std::to_string(WEXITSTATUS(status)) + " while being scanned";
  } else if (answer.empty()) {
    result.reason = "exited while being scanned without answering";
  } else {
    return from_answer(answer[0], answer.substr(1));
  }
  return result;
}

}  // namespace cohandle::detail
