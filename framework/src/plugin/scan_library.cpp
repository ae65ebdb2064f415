#include "scan_library.h"

#include "child_process.h"

#include <unistd.h>

#include <cmath>
#include <sstream>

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
  // fork without exec keeps the scan self-contained (no helper executable to find). The child
  // runs only the loader and the manifest code. glibc keeps malloc usable after fork, but any
  // other lock (the loader's, the library registry's) that another host thread holds at that
  // moment stays held in the child, which would show up as a hang: scan before starting workers.
  const ChildOutcome outcome = run_in_child(
      [&library](int fd) {
        char tag = kReasonTag;
        const std::string payload = read_in_process(library, &tag);
        if (!write_all(fd, std::string(1, tag) + payload)) ::_exit(1);
      },
      timeout_seconds);
  ScanResult result;
  if (!outcome.failure.empty()) {
    result.reason = "could not scan it: " + outcome.failure;
  } else if (outcome.timed_out) {
    result.reason = "hung while being scanned (no answer within " + seconds_text(timeout_seconds) + " s; killed)";
  } else if (outcome.signal != 0) {
    result.reason = "crashed with " + signal_name(outcome.signal) + " while being scanned";
  } else if (outcome.exit_code != 0) {
    result.reason = "exited with status " + std::to_string(outcome.exit_code) + " while being scanned";
  } else if (outcome.answer.empty()) {
    result.reason = "exited while being scanned without answering";
  } else {
    return from_answer(outcome.answer[0], outcome.answer.substr(1));
  }
  return result;
}

}  // namespace cohandle::detail
