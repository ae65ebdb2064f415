#include "cohandle/cache/stage_cache.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "cohandle/cache/sha256.h"
#include "../model/eigen_json.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

std::string utc_now() {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

bool plain_file_name(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name != "entry.json" &&
         name.find('/') == std::string::npos && name.find('\0') == std::string::npos;
}

bool read_bytes(const fs::path& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return false;
  *out = s.str();
  return true;
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// Why an entry folder is not a valid entry of `stage`/`key`, or "" when it is; fills `entry`.
std::string verify_entry(const fs::path& dir, const std::string& stage, const std::string& key, CacheEntry* entry) {
  std::string text;
  if (!read_bytes(dir / "entry.json", &text)) return "entry.json is missing or unreadable";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    return "entry.json is not valid JSON (truncated?)";
  }
  try {
    if (!j.is_object() || j.value("format", "") != "cohandle-stage-cache") return "entry.json is not a cohandle cache entry";
    const int version = detail::int_from_json(j.at("format_version"));
    if (version != kStageCacheFormatVersion) {
      return "format version " + std::to_string(version) + ", this cohandle reads " +
             std::to_string(kStageCacheFormatVersion);
    }
    const std::string stored_key = j.at("key").get<std::string>();
    const std::string stored_stage = j.at("stage").get<std::string>();
    if (stored_key != key || stored_stage != stage) {
      return "foreign entry: entry.json is for " + stored_stage + " key " + stored_key.substr(0, 12) + "..., not " +
             stage + " key " + key.substr(0, 12) + "...";
    }
    const nlohmann::json& components = j.at("components");
    if (sha256_hex(canonical_json(components)) != key) return "its key components do not hash to its key";
    entry->stage = stage;
    entry->key = StageKey{key, components};
    entry->info = j.value("info", nlohmann::json::object());
    entry->seconds = j.value("seconds", 0.0);
    entry->created = j.value("created", "");
    for (const nlohmann::json& p : j.at("payloads")) {
      const std::string name = p.at("name").get<std::string>();
      if (!plain_file_name(name)) return "payload name '" + name + "' is not a plain file name";
      const auto size = p.at("bytes").get<std::uint64_t>();
      std::string bytes;
      if (!read_bytes(dir / name, &bytes)) return "payload " + name + " is missing";
      if (bytes.size() != size) {
        return "payload " + name + " has " + std::to_string(bytes.size()) + " bytes, entry.json says " +
               std::to_string(size) + " (truncated?)";
      }
      if (sha256_hex(bytes) != p.at("sha256").get<std::string>()) return "payload " + name + " does not match its SHA-256 (corrupt)";
      entry->payloads.emplace(name, std::move(bytes));
    }
  } catch (const nlohmann::json::exception& e) {
    return std::string("entry.json lacks a field or has a wrong type: ") + e.what();
  }
  return {};
}

std::string folder_from_environment(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? std::string() : std::string(v);
}

}  // namespace

StageCache::StageCache(std::string folder, std::function<void(const std::string&)> warn)
    : folder_(std::move(folder)), warn_(std::move(warn)) {
  if (!warn_) warn_ = [](const std::string& line) { std::fprintf(stderr, "warning: %s\n", line.c_str()); };
}

std::string StageCache::entry_folder(const std::string& stage, const std::string& key) const {
  return (fs::path(folder_) / stage / key.substr(0, 2) / key).string();
}

void StageCache::warn_once(const std::string& entry, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (warned_.insert(entry).second) warn_("cache entry " + entry + ": " + reason);
}

std::optional<CacheEntry> StageCache::get(const std::string& stage, const std::string& key) {
  const fs::path dir = entry_folder(stage, key);
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.misses;
    return std::nullopt;
  }
  CacheEntry entry;
  const std::string why = verify_entry(dir, stage, key, &entry);
  if (!why.empty()) {
    warn_once(dir.string(), why + "; removed, recomputing");
    fs::remove_all(dir, ec);
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.rejected;
    ++stats_.misses;
    return std::nullopt;
  }
  fs::last_write_time(dir / "entry.json", fs::file_time_type::clock::now(), ec);  // last use, for pruning
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.hits;
  return entry;
}

void StageCache::reject(const std::string& stage, const std::string& key, const std::string& reason) {
  const std::string dir = entry_folder(stage, key);
  warn_once(dir, reason + "; removed, recomputing");
  std::error_code ec;
  fs::remove_all(dir, ec);
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.rejected;
  if (stats_.hits > 0) --stats_.hits;  // the caller counted it as a hit; it was not usable
  ++stats_.misses;
}

void StageCache::put(CacheEntry entry) {
  static std::atomic<unsigned long> counter{0};
  const fs::path dir = entry_folder(entry.stage, entry.key.key);
  const fs::path tmp = dir.parent_path() / (".tmp-" + entry.key.key + "-" + std::to_string(getpid()) + "-" +
                                            std::to_string(counter.fetch_add(1)));
  std::error_code ec;
  try {
    // Another process may be creating the same parent folders right now: that is no error.
    fs::create_directories(dir.parent_path(), ec);
    if (!fs::is_directory(dir.parent_path())) throw std::runtime_error("cannot create " + dir.parent_path().string());
    if (!fs::create_directory(tmp, ec) || ec) throw std::runtime_error("cannot create " + tmp.string());
    nlohmann::json payloads = nlohmann::json::array();
    for (const auto& [name, bytes] : entry.payloads) {
      if (!plain_file_name(name)) throw std::runtime_error("payload name '" + name + "' is not a plain file name");
      write_bytes(tmp / name, bytes);
      payloads.push_back({{"name", name}, {"sha256", sha256_hex(bytes)}, {"bytes", bytes.size()}});
    }
    nlohmann::json j = {{"format", "cohandle-stage-cache"},
                        {"format_version", kStageCacheFormatVersion},
                        {"stage", entry.stage},
                        {"key", entry.key.key},
                        {"components", entry.key.components},
                        {"payloads", payloads},
                        {"info", entry.info},
                        {"created", utc_now()},
                        {"seconds", entry.seconds}};
    write_bytes(tmp / "entry.json", j.dump(1) + "\n");  // last: an entry.json means a complete entry
    if (::rename(tmp.c_str(), dir.c_str()) != 0) {
      const int error = errno;
      fs::remove_all(tmp, ec);
      // Another process (or thread) stored the same key first: its entry is as good as ours.
      if (error != ENOTEMPTY && error != EEXIST) throw std::runtime_error(std::strerror(error));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.stored;
  } catch (const std::exception& e) {
    fs::remove_all(tmp, ec);
    bool first = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      first = stats_.write_failures++ == 0;
    }
    // One warning is enough: a folder that refuses one entry usually refuses them all.
    if (first) {
      warn_once(dir.string(), std::string("cannot be written (") + e.what() +
                                  "); the run goes on, storing nothing that fails to write");
    }
  }
}

CacheStats StageCache::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::string resolve_cache_folder(const std::string& option, bool no_cache) {
  if (no_cache) return {};
  if (!option.empty()) return option == "off" ? std::string() : option;
  const std::string env = folder_from_environment("COHANDLE_CACHE_DIR");
  if (!env.empty()) return env == "off" ? std::string() : env;
  const std::string xdg = folder_from_environment("XDG_CACHE_HOME");
  if (!xdg.empty()) return (fs::path(xdg) / "cohandle").string();
  const std::string home = folder_from_environment("HOME");
  if (!home.empty()) return (fs::path(home) / ".cache" / "cohandle").string();
  return {};
}

}  // namespace cohandle
