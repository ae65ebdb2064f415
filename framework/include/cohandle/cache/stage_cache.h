#pragma once
// StageCache: a folder of stage results addressed by their StageKey (docs/cache.md).
//
// An entry is <folder>/<stage>/<key[0:2]>/<key>/ holding entry.json (format version, stage, key,
// the key's components, every payload file's name, SHA-256 and size, extra figures, when it was
// created and how many seconds its computation took) and the payload files. Entries are written
// into a temporary sibling folder and renamed into place, so a reader never sees half an entry;
// when two processes store the same key, the first rename wins and the other discards its copy.
// A read checks the format version, that entry.json names the requested key (an entry copied
// under another key is foreign), and every payload's size and hash; an entry that fails is
// reported once (a warning naming it and why), removed, and treated as a miss.
//
// Every member function may be called from several threads at once.
#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "cohandle/cache/stage_key.h"
#include "cohandle/export.h"

namespace cohandle {

/// The format version written into entry.json; entries of another version are not read.
inline constexpr int kStageCacheFormatVersion = 1;

/// What one entry holds.
struct CacheEntry {
  std::string stage;                             ///< folder under the cache: segment, abstract, ...
  StageKey key;
  std::map<std::string, std::string> payloads;   ///< file name -> bytes
  nlohmann::json info = nlohmann::json::object();  ///< figures a stage keeps beside its result
  double seconds = 0.0;                          ///< how long the original computation took, s
  std::string created;                           ///< UTC time it was stored, ISO 8601
};

/// What one cache object did during its life.
struct CacheStats {
  int hits = 0;      ///< entries read and verified
  int misses = 0;    ///< keys not present (rejected entries count here too)
  int stored = 0;    ///< entries written by this object (a lost race counts: the entry is there)
  int rejected = 0;  ///< corrupt, truncated or foreign entries found and removed
  int write_failures = 0;  ///< entries that could not be written (a warning each; the run goes on)
};

class COHANDLE_EXPORT StageCache {
 public:
  /// `folder` is created on first store. `warn` receives each warning line (default: stderr,
  /// prefixed with "warning: ").
  explicit StageCache(std::string folder, std::function<void(const std::string&)> warn = {});

  /// The cache's folder, as given.
  const std::string& folder() const { return folder_; }

  /// The verified entry of `key` in `stage`, or nothing (absent, or rejected and removed). The
  /// entry's time of last use is set to now (for pruning). Never throws for a bad entry.
  std::optional<CacheEntry> get(const std::string& stage, const std::string& key);

  /// Stores `entry` (its stage, key, payloads, info, seconds; `created` is set here). Payload
  /// names must be plain file names. A failure to write is a warning, not an exception: the
  /// cache only saves time.
  void put(CacheEntry entry);

  /// Removes the entry of `key` in `stage`, warning once with `reason`: for a caller that found
  /// a verified entry's payload unusable (it does not decode).
  void reject(const std::string& stage, const std::string& key, const std::string& reason);

  /// The folder of the entry of `key` in `stage` (whether or not it exists).
  std::string entry_folder(const std::string& stage, const std::string& key) const;

  /// What this object did so far: hits, misses, entries stored and rejected, write failures.
  CacheStats stats() const;

 private:
  void warn_once(const std::string& entry, const std::string& reason);

  std::string folder_;
  std::function<void(const std::string&)> warn_;
  mutable std::mutex mutex_;
  std::set<std::string> warned_;
  CacheStats stats_;
};

/// The cache folder a `cohandle run` uses: `option` when not empty ("off" turns the cache off),
/// else $COHANDLE_CACHE_DIR (same rule), else $XDG_CACHE_HOME/cohandle, else
/// $HOME/.cache/cohandle. Returns "" for no cache (also when none of them is set).
COHANDLE_EXPORT std::string resolve_cache_folder(const std::string& option, bool no_cache);

}  // namespace cohandle
