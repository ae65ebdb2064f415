#include <cstdlib>
#include <set>

#include <boost/filesystem/operations.hpp>
#include <boost/filesystem/path.hpp>

#include "cohandle/plugin/plugin_host.h"

#ifndef COHANDLE_INSTALL_PLUGIN_DIR
#error "COHANDLE_INSTALL_PLUGIN_DIR must name the installed plugin folder"
#endif
#ifndef COHANDLE_RELATIVE_PLUGIN_DIR
#error "COHANDLE_RELATIVE_PLUGIN_DIR must name the installed plugin folder relative to the installed command"
#endif

namespace cohandle {

namespace {

namespace fs = boost::filesystem;

// The key two spellings of one folder share; works for folders that do not exist.
std::string identity(const std::string& entry) {
  boost::system::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(entry).lexically_normal(), ec);
  if (ec) p = fs::absolute(entry).lexically_normal();
  // Boost spells a trailing separator as a final "." component.
  while (p.filename_is_dot() && p.has_parent_path()) p = p.parent_path();
  return p.string();
}

// The plugin folders beside the running executable: the build tree's bin/../lib/cohandle/plugins,
// and the installed layout's <bindir>/<relative plugin dir>, which differ when the install's
// libdir is not "lib" (e.g. lib/x86_64-linux-gnu).
std::vector<std::string> executable_plugin_dirs() {
  boost::system::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return {};
  const fs::path bin = exe.parent_path();
  return {(bin / ".." / "lib" / "cohandle" / "plugins").lexically_normal().string(),
          (bin / COHANDLE_RELATIVE_PLUGIN_DIR).lexically_normal().string()};
}

}  // namespace

std::vector<std::string> plugin_search_path(const std::vector<std::string>& cli_paths) {
  std::vector<std::string> candidates = cli_paths;
  if (const char* env = std::getenv("COHANDLE_PLUGIN_PATH")) {
    const std::string text = env;
    std::size_t start = 0;
    while (start <= text.size()) {
      std::size_t end = text.find(':', start);
      if (end == std::string::npos) end = text.size();
      if (end > start) candidates.push_back(text.substr(start, end - start));
      start = end + 1;
    }
  }
  for (const std::string& dir : executable_plugin_dirs()) candidates.push_back(dir);
  candidates.push_back(COHANDLE_INSTALL_PLUGIN_DIR);

  std::vector<std::string> path;
  std::set<std::string> seen;
  for (const std::string& c : candidates) {
    if (c.empty()) continue;
    if (seen.insert(identity(c)).second) path.push_back(c);
  }
  return path;
}

}  // namespace cohandle
