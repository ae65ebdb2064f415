#pragma once
// Shared by the scale tests: a small pipeline, cache entry counts, and the comparison of two
// run folders' products byte for byte.
#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace cohandle::test {

/// Six generated cars through every stage, one edit deformed by arap.
inline const char* kScalePipeline =
    "version: 1\nname: scale\nseed: 1\ncollection: { generate: cars, count: 6, seed: 2, density: 0.5 }\n"
    "stages:\n  segment: { plugin: given-labels }\n  abstract: { plugin: primitive-fit }\n"
    "  cluster: { plugin: constrained-mean-shift }\n  propagate: { plugin: lp }\n  deform: { plugin: arap }\n"
    "tasks:\n  - edit: { shape: car-01, handle: \"wheel-front-left:radial\", set: { r: \"+10%\" } }\n"
    "output: { segments: true, dir: out/scale }\n";

/// kScalePipeline with a co-deformation too: edits on every model, for the task shards.
inline const char* kTaskPipeline =
    "version: 1\nname: tasks\nseed: 1\ncollection: { generate: cars, count: 6, seed: 2, density: 0.5 }\n"
    "stages:\n  segment: { plugin: given-labels }\n  abstract: { plugin: primitive-fit }\n"
    "  cluster: { plugin: constrained-mean-shift }\n  propagate: { plugin: lp }\n  deform: { plugin: arap }\n"
    "tasks:\n  - edit: { shape: car-01, handle: \"wheel-front-left:radial\", set: { r: \"+10%\" } }\n"
    "  - co-deform: { shape: car-03, handle: \"wheel-front-left:radial\", set: { r: \"+20%\" } }\n"
    "output: { segments: false, dir: out/tasks }\n";

/// Four small generated cars through the analysis only (no tasks): the pipeline of the sweep tests.
inline const char* kSweepPipeline =
    "version: 1\nname: sweepbase\nseed: 1\ncollection: { generate: cars, count: 4, seed: 2, density: 0.3 }\n"
    "stages:\n  segment: { plugin: given-labels }\n  abstract: { plugin: primitive-fit }\n"
    "  cluster: { plugin: constrained-mean-shift }\noutput: { segments: false }\n";

/// Entries of `stage` in the cache folder `cache` (complete ones: their entry.json is there).
/// Safe while a writer runs: it walks the fixed layout stage/prefix/key/entry.json and never
/// descends into the `.tmp-` folders that a writer renames or removes under it.
inline std::size_t count_entries(const std::string& cache, const std::string& stage) {
  namespace fs = std::filesystem;
  std::size_t n = 0;
  std::error_code ec;
  const fs::path root = fs::path(cache) / stage;
  for (fs::directory_iterator p(root, ec), end; !ec && p != end; p.increment(ec)) {
    if (p->path().filename().string().size() != 2) continue;
    std::error_code inner;
    for (fs::directory_iterator e(p->path(), inner); !inner && e != end; e.increment(inner)) {
      if (e->path().filename().string().rfind(".tmp-", 0) == 0) continue;
      std::error_code gone;
      n += fs::exists(e->path() / "entry.json", gone) ? 1 : 0;
    }
  }
  return n;
}

/// The same files in both run folders, and the same bytes in each except the files that carry
/// timings (results.json, edit_plan.json, deform.json), whose results are compared without them
/// (and without the keys in `also_ignore`).
inline void expect_same_outputs(const std::filesystem::path& a, const std::filesystem::path& b,
                                const std::set<std::string>& also_ignore = {}) {
  std::set<std::string> files_a, files_b;
  for (const auto& e : std::filesystem::recursive_directory_iterator(a)) {
    if (e.is_regular_file()) files_a.insert(std::filesystem::relative(e.path(), a).string());
  }
  for (const auto& e : std::filesystem::recursive_directory_iterator(b)) {
    if (e.is_regular_file()) files_b.insert(std::filesystem::relative(e.path(), b).string());
  }
  ASSERT_EQ(files_a, files_b);
  std::size_t meshes = 0;
  for (const std::string& f : files_a) {
    const std::string name = std::filesystem::path(f).filename().string();
    const std::string x = read_file((a / f).string()), y = read_file((b / f).string());
    if (name == "results.json") {
      EXPECT_EQ(nlohmann::json::parse(x).at("metrics").size(), nlohmann::json::parse(y).at("metrics").size());
      continue;
    }
    if (name == "edit_plan.json" || name == "deform.json") {
      nlohmann::json jx = nlohmann::json::parse(x), jy = nlohmann::json::parse(y);
      for (const char* timing : {"seconds", "solve_seconds", "precompute_seconds", "prepare_seconds"}) {
        jx.erase(timing);
        jy.erase(timing);
      }
      for (const std::string& key : also_ignore) {
        jx.erase(key);
        jy.erase(key);
      }
      EXPECT_EQ(jx, jy) << f;
      continue;
    }
    meshes += name.size() > 4 && name.compare(name.size() - 4, 4, ".obj") == 0 ? 1 : 0;
    EXPECT_TRUE(x == y) << f << " differs";
  }
  EXPECT_GT(meshes, 10u);
  EXPECT_TRUE(files_a.count("handles.json"));
}

}  // namespace cohandle::test
