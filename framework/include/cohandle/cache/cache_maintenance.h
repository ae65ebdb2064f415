#pragma once
// What a stage cache folder holds, and clearing or pruning it (`cohandle cache info|clear|prune`,
// docs/cache.md). Only entry folders (<stage>/<xx>/<64 hex digits>/) and the temporary folders
// of interrupted writes are ever removed, so pointing these at a wrong folder deletes nothing else.
#include <cstdint>
#include <string>
#include <vector>

#include "cohandle/export.h"

namespace cohandle {

struct CacheStageUsage {
  std::string stage;
  int entries = 0;
  std::uintmax_t bytes = 0;  ///< payloads and entry.json files
};

struct CacheUsage {
  std::string folder;
  std::vector<CacheStageUsage> stages;  ///< by stage name
  int entries = 0;
  std::uintmax_t bytes = 0;
};

/// Counts the entries and bytes per stage of the cache at `folder` (a missing folder is empty).
COHANDLE_EXPORT CacheUsage cache_usage(const std::string& folder);

/// One line per stage and a total, sizes in human units.
COHANDLE_EXPORT std::string format_cache_usage(const CacheUsage& usage);

/// Removes every entry (and leftover temporary folder) of the cache at `folder`; returns how
/// many entries were removed.
COHANDLE_EXPORT int clear_cache(const std::string& folder);

struct PruneSummary {
  int removed = 0;
  std::uintmax_t removed_bytes = 0;
  std::uintmax_t remaining_bytes = 0;
};

/// Removes the least recently used entries (by the time of their last read or write) until the
/// cache holds at most `max_bytes`.
COHANDLE_EXPORT PruneSummary prune_cache(const std::string& folder, std::uintmax_t max_bytes);

/// Parses a size such as "500M", "2G", "1.5GiB" or "123456" (bytes); K, M, G, T are powers of
/// 1024. Throws InputError for anything else.
COHANDLE_EXPORT std::uintmax_t parse_size(const std::string& text);

}  // namespace cohandle
