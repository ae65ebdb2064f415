#pragma once
// What the stage steps of run_pipeline share (private to framework/src/pipeline): the run's
// state, stage creation, the components of cache keys, and get_or_compute, the one place where a
// stage's result meets the stage cache (docs/cache.md).
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cohandle/cache/sha256.h"
#include "cohandle/cache/stage_cache.h"
#include "cohandle/cache/stage_key.h"
#include "cohandle/core/progress.h"
#include "cohandle/model/collection.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/pipeline/run_pipeline.h"
#include "cohandle/plugin/guarded_call.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/stage.h"
#include "cohandle/version.h"

namespace cohandle::stage_step {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// What the stages of one run share.
struct RunState {
  const Pipeline& pipeline;
  PluginHost& host;
  Collection& collection;
  int threads;
  bool quiet;
  nlohmann::json& metrics;
  nlohmann::json& stage_results;
  fs::path work_dir;
  std::vector<std::string> products;
  StageCache* cache = nullptr;                  ///< nullptr: every stage computes
  nlohmann::json keys = nlohmann::json::array();  ///< keys.json: every item's key and its components
  std::vector<std::string> shape_keys;            ///< per shape, shape_sha256
  std::map<std::string, std::string> library_hashes;  ///< library path -> SHA-256, hashed once per run
  std::vector<std::string> notes;  ///< fallbacks and warnings, also in results.json
  bool isolate = false;            ///< RunOptions::isolate
  AnalysisResult* analysis = nullptr;  ///< RunOptions::analysis
  // A shard of the collection-wide or task phase (run_shard): it writes no outputs, and with
  // `owned_models` it plans and deforms only the models marked there.
  bool write_outputs = true;
  bool run_tasks = true;                        ///< false: the stages up to learn only
  const std::vector<char>* owned_models = nullptr;  ///< per shape; nullptr: every model
  std::size_t edits_computed = 0, edits_loaded = 0;  ///< deformations (plans without a deform stage)
};

/// A call into plugin `plugin_name`'s stage `spec` under the run's fault policy: the stage's
/// `time_limit`, and with `--isolate` a child process of its own (guarded_call), the result
/// crossing the process boundary as JSON, which every stage result type reads back exactly.
/// The fault policy of stage `spec` in this run.
inline FaultPolicy fault_policy(const RunState& state, const StageSpec& spec) {
  FaultPolicy policy;
  policy.isolate = state.isolate;
  policy.time_limit_seconds = spec.time_limit_seconds;
  policy.time_limit_key = "stages." + to_string(spec.kind) + ".time_limit";
  return policy;
}

/// The JSON path of the first number in `j` that is NaN or infinite ("" for `j` itself), or
/// nullopt when all are finite. JSON text has no such numbers: they would cross the process
/// boundary as null.
inline std::optional<std::string> first_non_finite(const nlohmann::json& j, const std::string& path = "") {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (!std::isfinite(v)) return path;
    return std::nullopt;
  }
  if (j.is_array()) {
    for (std::size_t k = 0; k < j.size(); ++k) {
      if (auto p = first_non_finite(j[k], path + "[" + std::to_string(k) + "]")) return p;
    }
  } else if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      if (auto p = first_non_finite(value, path + "." + key)) return p;
    }
  }
  return std::nullopt;
}

/// `to_json` / `from_json` carry the result for types without nlohmann conversions.
template <class T, class F>
T plugin_call(const RunState& state, const StageSpec& spec, const std::string& plugin_name, F&& fn,
              const std::function<nlohmann::json(const T&)>& to_json = nullptr,
              const std::function<T(const nlohmann::json&)>& from_json = nullptr) {
  const FaultPolicy policy = fault_policy(state, spec);
  if (!policy.isolate) {
    std::optional<T> result;
    run_with_time_limit(plugin_name, spec.plugin, policy, [&] { result.emplace(fn()); });
    return std::move(*result);
  }
  const nlohmann::json j = guarded_call(plugin_name, spec.plugin, policy, [&]() -> nlohmann::json {
    nlohmann::json out;
    if (to_json) {
      out = to_json(fn());
    } else if constexpr (std::is_constructible_v<nlohmann::json, T>) {
      out = nlohmann::json(fn());
    } else {
      throw std::logic_error("plugin_call: no JSON conversion for this result");
    }
    // Checked in the child, where the numbers still are: the parent would read null.
    if (const auto where = first_non_finite(out)) {
      throw PluginError(plugin_name, spec.plugin, "returned a non-finite number (at result" + *where + ")");
    }
    return out;
  });
  try {
    if (from_json) return from_json(j);
    if constexpr (std::is_constructible_v<nlohmann::json, T>) {
      return j.template get<T>();
    } else {
      throw std::logic_error("plugin_call: no JSON conversion for this result");
    }
  } catch (const nlohmann::json::exception& e) {
    // JSON has no NaN or infinity: a result holding them arrives as null.
    throw PluginError(plugin_name, spec.plugin,
                      std::string("returned a result that does not read back (non-finite numbers?): ") + e.what());
  }
}

inline StageContext make_context(const RunState& state, Progress& progress) {
  StageContext context;
  context.threads = state.threads;
  context.seed = state.pipeline.seed;
  context.progress = [&progress](std::size_t done, std::size_t total) { progress.update(done, total); };
  return context;
}

template <class Interface>
std::shared_ptr<Interface> create_stage(RunState& state, const StageSpec& spec, std::string* plugin_name) {
  const PluginInfo* plugin = state.host.find_plugin(spec.kind, spec.plugin);
  *plugin_name = plugin ? plugin->name : spec.plugin;
  auto stage = std::dynamic_pointer_cast<Interface>(state.host.create(spec.kind, spec.plugin, spec.params));
  if (!stage) throw PluginError(*plugin_name, spec.plugin, "the created object is not a " + to_string(spec.kind) + " stage");
  return stage;
}

// ---- keys (docs/cache.md) ----

inline std::string library_sha256(RunState& state, const std::string& path) {
  auto it = state.library_hashes.find(path);
  if (it != state.library_hashes.end()) return it->second;
  std::string hash;
  try {
    hash = sha256_file(path);
  } catch (const std::exception&) {
    // Without the library's hash its results cannot be told apart from another build's: this
    // value never equals a real hash, and differs per run, so nothing is reused.
    hash = "unreadable:" + path + ":" + std::to_string(getpid());
  }
  state.library_hashes.emplace(path, hash);
  return hash;
}

// What identifies a plugin stage's code and settings.
inline nlohmann::json plugin_components(RunState& state, const StageSpec& spec) {
  nlohmann::json c = {{"stage", to_string(spec.kind)}, {"plugin", spec.plugin}, {"params", spec.params}};
  if (const PluginInfo* plugin = state.host.find_plugin(spec.kind, spec.plugin)) {
    c["plugin_name"] = plugin->name;
    c["plugin_version"] = plugin->version;
    c["library_sha256"] = library_sha256(state, plugin->library_path);
  }
  return c;
}

// What identifies the framework code a stage runs (seed features, learning, task planning).
inline nlohmann::json core_components(RunState& state) {
  return {{"cohandle_version", version()}, {"library_sha256", library_sha256(state, core_library_path())}};
}

inline std::string shape_item(const std::string& id) { return "shape[" + id + "]"; }

inline StageKey record_key(RunState& state, const std::string& item, nlohmann::json components) {
  StageKey key = make_stage_key(std::move(components));
  state.keys.push_back({{"item", item}, {"key", key.key}, {"components", key.components}});
  return key;
}

// ---- get or compute: the one place where stage results meet the cache ----

using Payloads = std::map<std::string, std::string>;

// How a stage's result becomes payload files and back.
template <class T>
struct Codec {
  std::function<Payloads(const T&)> encode;
  std::function<T(const Payloads&)> decode;
};

inline std::string to_cbor_bytes(const nlohmann::json& j) {
  const std::vector<std::uint8_t> bytes = nlohmann::json::to_cbor(j);
  return std::string(bytes.begin(), bytes.end());
}

// Read through a byte pointer range: about twice as fast as nlohmann's std::string input.
inline nlohmann::json from_cbor_bytes(const std::string& bytes) {
  const auto* begin = reinterpret_cast<const std::uint8_t*>(bytes.data());
  return nlohmann::json::from_cbor(begin, begin + bytes.size());
}

// A value type with exact JSON round trips, stored as CBOR (binary, doubles exact, compact).
template <class T>
Codec<T> cbor_codec() {
  return {[](const T& value) { return Payloads{{"result.cbor", to_cbor_bytes(nlohmann::json(value))}}; },
          [](const Payloads& p) { return from_cbor_bytes(p.at("result.cbor")).get<T>(); }};
}

template <class T>
struct StepOutcome {
  T value{};
  nlohmann::json info = nlohmann::json::object();  ///< figures stored beside the result
  bool cached = false;
  double computed_seconds = 0.0;  ///< of the computation that made the result (now or then)
};

// Loads the result of `key` from the cache, or runs `compute(info)` and stores its result.
// `compute` may add figures to `info` that the run needs besides the result (they come back on
// a hit). An entry whose payload does not decode is removed and recomputed.
template <class T, class Compute>
StepOutcome<T> get_or_compute(RunState& state, const std::string& stage, const StageKey& key, Compute&& compute,
                              const Codec<T>& codec = cbor_codec<T>()) {
  StepOutcome<T> out;
  if (state.cache) {
    if (std::optional<CacheEntry> entry = state.cache->get(stage, key.key)) {
      try {
        out.value = codec.decode(entry->payloads);
        out.info = entry->info;
        out.cached = true;
        out.computed_seconds = entry->seconds;
        return out;
      } catch (const std::exception& e) {
        state.cache->reject(stage, key.key, std::string("its payload does not decode (") + e.what() + ")");
      }
    }
  }
  const auto start = Clock::now();
  out.value = compute(out.info);
  out.computed_seconds = seconds_since(start);
  if (state.cache) {
    CacheEntry entry;
    entry.stage = stage;
    entry.key = key;
    entry.payloads = codec.encode(out.value);
    entry.info = out.info;
    entry.seconds = out.computed_seconds;
    state.cache->put(std::move(entry));
  }
  return out;
}

// One stage's entry of results.json `stages`. Stages keyed per shape or per task pass their
// items' keys and how many were loaded; `computed_seconds` (original computation time, summed
// over the items loaded) is given when anything came from the cache.
struct StageRecord {
  StageRecord(std::string stage_name, std::string plugin_name)
      : stage(std::move(stage_name)), plugin(std::move(plugin_name)), start(Clock::now()) {}
  std::string stage, plugin;
  Clock::time_point start;
  double seconds = -1.0;  ///< time spent this run; < 0: since `start`
  std::size_t items = 0, loaded = 0;
  double loaded_seconds = 0.0;  ///< original seconds of the loaded items
  nlohmann::json keys = nlohmann::json::object();  ///< item -> key, for stages keyed per item
  std::string key;  ///< for a collection-wide stage
};

inline void record_stage(RunState& state, const StageRecord& r) {
  nlohmann::json j = {{"stage", r.stage}, {"plugin", r.plugin}, {"seconds", r.seconds < 0 ? seconds_since(r.start) : r.seconds}};
  j["cached"] = r.items > 0 && r.loaded == r.items;
  if (!r.key.empty()) {
    j["key"] = r.key;
  } else {
    j["keys"] = r.keys;
    j["items"] = r.items;
    j["cached_items"] = r.loaded;
  }
  if (r.loaded > 0) j["computed_seconds"] = r.loaded_seconds;
  state.stage_results.push_back(std::move(j));
}

template <class T>
void record_step(RunState& state, StageRecord r, const StageKey& key, const StepOutcome<T>& outcome) {
  r.items = 1;
  r.loaded = outcome.cached ? 1 : 0;
  r.loaded_seconds = outcome.computed_seconds;
  r.key = key.key;
  record_stage(state, r);
}

}  // namespace cohandle::stage_step
