#pragma once
// Helpers for the SDK tests: the SDK header list and the cohandle headers a header includes.
#include <fstream>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>

#include "support/build_paths.h"

namespace cohandle::test {

/// The SDK headers (paths below cohandle/, e.g. "model/mesh.h"), as framework/CMakeLists.txt
/// lists them, plus the generated export.h.
inline std::set<std::string> sdk_headers() {
  const std::string list = std::string(COHANDLE_BINARY_DIR) + "/sdk_headers.txt";
  std::ifstream in(list);
  if (!in) throw std::runtime_error("cannot read " + list);
  std::set<std::string> headers;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) headers.insert(line);
  }
  return headers;
}

/// The cohandle headers `file` includes, below cohandle/ ("stages/stage.h"), whether written
/// with quotes or angle brackets.
inline std::set<std::string> cohandle_includes(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file);
  static const std::regex include(R"re(^\s*#\s*include\s*["<]cohandle/([^">]+)[">])re");
  std::set<std::string> found;
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, include)) found.insert(m[1]);
  }
  return found;
}

}  // namespace cohandle::test
