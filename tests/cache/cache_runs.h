#pragma once
// Shared by the end-to-end cache tests: a small pipeline over generated cars with one edit, runs
// of it against an explicit cache folder, and readers of what a run wrote.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace cohandle::test {

struct CachePipeline {
  std::string collection = "{ generate: cars, count: 4, seed: 3 }";
  std::string clusterer = "constrained-mean-shift";
  std::string cluster_params = "{}";
  std::string deformer = "arap";
};

inline std::string cache_pipeline(const CachePipeline& p) {
  return "version: 1\nname: cache-test\nseed: 1\n"
         "collection: " + p.collection + "\n"
         "stages:\n"
         "  segment: { plugin: given-labels }\n"
         "  abstract: { plugin: primitive-fit }\n"
         "  cluster: { plugin: " + p.clusterer + ", params: " + p.cluster_params + " }\n"
         "  propagate: { plugin: sqp }\n"
         "  deform: { plugin: " + p.deformer + " }\n"
         "tasks:\n"
         "  - edit: { shape: car-01, handle: \"wheel-front-left:radial\", set: { r: \"+20%\" } }\n"
         "output: { segments: true }\n";
}

inline nlohmann::json read_json(const std::filesystem::path& file) {
  return nlohmann::json::parse(read_file(file.string()));
}

/// results.json's `stages` entry of `stage`.
inline nlohmann::json stage_entry(const nlohmann::json& results, const std::string& stage) {
  for (const nlohmann::json& s : results.at("stages")) {
    if (s.at("stage") == stage) return s;
  }
  ADD_FAILURE() << "no stage " << stage << " in results.json";
  return nlohmann::json::object();
}

/// stage -> cached flag, for the stages that can be cached.
inline std::map<std::string, bool> cached_flags(const nlohmann::json& results) {
  std::map<std::string, bool> out;
  for (const nlohmann::json& s : results.at("stages")) {
    if (s.contains("cached")) out[s.at("stage").get<std::string>()] = s.at("cached").get<bool>();
  }
  return out;
}

/// `j` without the timings (every member whose name contains "seconds"), which differ between
/// computations.
inline nlohmann::json untimed(const nlohmann::json& j) {
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const nlohmann::json& v : j) out.push_back(untimed(v));
    return out;
  }
  if (!j.is_object()) return j;
  nlohmann::json out = nlohmann::json::object();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key().find("seconds") == std::string::npos) out[it.key()] = untimed(it.value());
  }
  return out;
}

/// The metrics without the timings.
inline nlohmann::json untimed_metrics(const nlohmann::json& results) { return untimed(results.at("metrics")); }

/// Every file under `root` (relative path -> bytes), results.json and keys.json aside.
inline std::map<std::string, std::string> product_files(const std::filesystem::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = std::filesystem::relative(e.path(), root).string();
    if (rel == "results.json" || rel == "keys.json") continue;
    out[rel] = read_file(e.path().string());
  }
  return out;
}

/// product_files with the timings taken out of the JSON files that hold some (edit plans,
/// deform.json): for comparing two computations rather than a computation and a load.
inline std::map<std::string, std::string> untimed_product_files(const std::filesystem::path& root) {
  std::map<std::string, std::string> out = product_files(root);
  for (auto& [name, bytes] : out) {
    if (name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0) bytes = untimed(nlohmann::json::parse(bytes)).dump(1);
  }
  return out;
}

/// Runs `cohandle run` of the pipeline file in `dir` into `out` with the cache `cache`.
inline nlohmann::json run_cached(const std::filesystem::path& dir, const std::string& pipeline_file,
                                 const std::string& out, const std::string& cache, const std::string& extra = "") {
  const CommandResult r =
      run_cohandle("run " + pipeline_file + " --quiet --out " + out + " --cache '" + cache + "' " + extra, dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return nlohmann::json::object();
  nlohmann::json results = read_json(dir / out / "results.json");
  results["stderr"] = r.err;
  return results;
}

}  // namespace cohandle::test
