#include "cohandle/cache/cache_maintenance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "cohandle/error.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

bool is_key(const std::string& name) {
  return name.size() == 64 && name.find_first_not_of("0123456789abcdef") == std::string::npos;
}

struct EntryFolder {
  std::string stage;
  fs::path path;
  std::uintmax_t bytes = 0;
  fs::file_time_type used;
};

std::uintmax_t folder_bytes(const fs::path& dir) {
  std::uintmax_t total = 0;
  std::error_code ec;
  for (const auto& f : fs::directory_iterator(dir, ec)) {
    if (f.is_regular_file(ec)) total += f.file_size(ec);
  }
  return total;
}

// Every entry folder, and (in `leftovers`) the temporary folders of writes that never finished.
std::vector<EntryFolder> list_entries(const fs::path& root, std::vector<fs::path>* leftovers) {
  std::vector<EntryFolder> out;
  std::error_code ec;
  for (const auto& stage : fs::directory_iterator(root, ec)) {
    if (!stage.is_directory(ec)) continue;
    for (const auto& prefix : fs::directory_iterator(stage.path(), ec)) {
      const std::string p = prefix.path().filename().string();
      if (!prefix.is_directory(ec) || p.size() != 2 || p.find_first_not_of("0123456789abcdef") != std::string::npos) continue;
      for (const auto& e : fs::directory_iterator(prefix.path(), ec)) {
        const std::string name = e.path().filename().string();
        if (!e.is_directory(ec)) continue;
        if (is_key(name) && name.compare(0, 2, p) == 0) {
          EntryFolder f{stage.path().filename().string(), e.path(), folder_bytes(e.path()), {}};
          f.used = fs::last_write_time(e.path() / "entry.json", ec);
          if (ec) f.used = fs::file_time_type::min();
          out.push_back(std::move(f));
        } else if (leftovers && name.rfind(".tmp-", 0) == 0 && is_key(name.substr(5, 64))) {
          leftovers->push_back(e.path());
        }
      }
    }
  }
  return out;
}

std::string human_bytes(std::uintmax_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 4) {
    v /= 1024.0;
    ++u;
  }
  char text[32];
  std::snprintf(text, sizeof text, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return text;
}

}  // namespace

CacheUsage cache_usage(const std::string& folder) {
  CacheUsage usage;
  usage.folder = folder;
  std::map<std::string, CacheStageUsage> per_stage;
  for (const EntryFolder& e : list_entries(folder, nullptr)) {
    CacheStageUsage& s = per_stage[e.stage];
    s.stage = e.stage;
    ++s.entries;
    s.bytes += e.bytes;
    ++usage.entries;
    usage.bytes += e.bytes;
  }
  for (auto& [name, s] : per_stage) usage.stages.push_back(s);
  return usage;
}

std::string format_cache_usage(const CacheUsage& usage) {
  std::string out = "cache " + usage.folder + "\n";
  for (const CacheStageUsage& s : usage.stages) {
    out += "  " + s.stage + ": " + std::to_string(s.entries) + (s.entries == 1 ? " entry, " : " entries, ") +
           human_bytes(s.bytes) + "\n";
  }
  out += "  total: " + std::to_string(usage.entries) + (usage.entries == 1 ? " entry, " : " entries, ") +
         human_bytes(usage.bytes) + " (" + std::to_string(usage.bytes) + " bytes)\n";
  return out;
}

int clear_cache(const std::string& folder) {
  std::vector<fs::path> leftovers;
  std::vector<EntryFolder> entries = list_entries(folder, &leftovers);
  std::error_code ec;
  for (const EntryFolder& e : entries) fs::remove_all(e.path, ec);
  for (const fs::path& p : leftovers) fs::remove_all(p, ec);
  return static_cast<int>(entries.size());
}

PruneSummary prune_cache(const std::string& folder, std::uintmax_t max_bytes) {
  std::vector<EntryFolder> entries = list_entries(folder, nullptr);
  std::sort(entries.begin(), entries.end(), [](const EntryFolder& a, const EntryFolder& b) {
    return a.used != b.used ? a.used < b.used : a.path < b.path;
  });
  PruneSummary summary;
  for (const EntryFolder& e : entries) summary.remaining_bytes += e.bytes;
  std::error_code ec;
  for (const EntryFolder& e : entries) {
    if (summary.remaining_bytes <= max_bytes) break;
    fs::remove_all(e.path, ec);
    ++summary.removed;
    summary.removed_bytes += e.bytes;
    summary.remaining_bytes -= e.bytes;
  }
  return summary;
}

std::uintmax_t parse_size(const std::string& text) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  std::string unit = text.substr(used);
  if (!unit.empty() && unit.back() == 'B') unit.pop_back();
  if (unit.size() == 2 && unit[1] == 'i') unit.pop_back();
  const std::map<std::string, double> scale = {{"", 1.0},           {"K", 1024.0},
                                               {"M", 1048576.0},    {"G", 1073741824.0},
                                               {"T", 1099511627776.0}};
  auto it = scale.find(unit);
  if (used == 0 || it == scale.end() || !std::isfinite(value) || value < 0) {
    throw InputError("'" + text + "' is not a size; write bytes or a number with K, M, G or T (powers of 1024), e.g. 500M");
  }
  return static_cast<std::uintmax_t>(value * it->second);
}

}  // namespace cohandle
