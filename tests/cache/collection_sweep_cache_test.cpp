// The cache over folder collections (a changed file recomputes its shape only), over a sweep
// (a sweep over deformers segments, abstracts and clusters once) and explain's errors.
#include <filesystem>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cache_runs.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;
using namespace cohandle::test;

namespace {

// Moves the first vertex of an OBJ file a little along x.
void nudge_first_vertex(const std::string& path) {
  std::istringstream in(read_file(path));
  std::ostringstream out;
  std::string line;
  bool done = false;
  while (std::getline(in, line)) {
    if (!done && line.rfind("v ", 0) == 0) {
      std::istringstream v(line.substr(2));
      double x, y, z;
      v >> x >> y >> z;
      std::ostringstream moved;
      moved.precision(17);
      moved << "v " << x + 1e-3 << " " << y << " " << z;
      line = moved.str();
      done = true;
    }
    out << line << "\n";
  }
  ASSERT_TRUE(done) << path;
  write_file(path, out.str());
}

}  // namespace

TEST(FolderCollectionCache, a_changed_file_recomputes_the_abstraction_of_its_shape_only) {
  TempDir dir;
  ASSERT_EQ(run_cohandle("generate cars --count 4 --seed 3 --out gen", dir.path().string()).exit_code, 0);
  CachePipeline p;
  p.collection = "{ path: gen }";
  write_file(dir / "p.yaml", cache_pipeline(p));
  const nlohmann::json first = run_cached(dir.path(), "p.yaml", "a", dir / "cache");
  ASSERT_FALSE(first.empty());
  nudge_first_vertex(dir / "gen/car-02.obj");
  const nlohmann::json second = run_cached(dir.path(), "p.yaml", "b", dir / "cache");
  const nlohmann::json abstract = stage_entry(second, "abstract");
  EXPECT_EQ(abstract["items"], 4);
  EXPECT_EQ(abstract["cached_items"], 3);
  EXPECT_FALSE(abstract["cached"]);
  const nlohmann::json before = stage_entry(first, "abstract")["keys"], after = abstract["keys"];
  for (const char* shape : {"car-00", "car-01", "car-03"}) EXPECT_EQ(before[shape], after[shape]) << shape;
  EXPECT_NE(before["car-02"], after["car-02"]);
  EXPECT_FALSE(stage_entry(second, "segment")["cached"]) << "the segmenter sees the whole collection";

  const CommandResult e = run_cohandle("explain a b", dir.path().string());
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.out.find("shape[car-02]: content_sha256"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("abstract: 1 of 4 changed"), std::string::npos) << e.out;
  // The segmentation of car-02 is the same (its labels did not move): only its shape input changed.
  EXPECT_NE(e.out.find("abstract[car-02]: input shape changed (because shape[car-02]: content_sha256"), std::string::npos)
      << e.out;
  EXPECT_NE(e.out.find("segment: input shapes (shape[car-02]) changed"), std::string::npos) << e.out;
}

TEST(FolderCollectionCache, a_collection_changed_everywhere_is_explained_item_by_item_in_short_lines) {
  TempDir dir;
  CachePipeline p;
  p.collection = "{ generate: cars, count: 6, seed: 3 }";
  write_file(dir / "p.yaml", cache_pipeline(p));
  ASSERT_FALSE(run_cached(dir.path(), "p.yaml", "a", dir / "cache").empty());
  p.collection = "{ generate: cars, count: 6, seed: 4 }";
  write_file(dir / "q.yaml", cache_pipeline(p));
  ASSERT_FALSE(run_cached(dir.path(), "q.yaml", "b", dir / "cache").empty());
  const CommandResult e = run_cohandle("explain a b", dir.path().string());
  ASSERT_EQ(e.exit_code, 0) << e.err;
  // Every shape changed: each is listed once at the origin, and each item below names at most a
  // few origins, its own shape first, then how many more.
  const std::string origin = e.out.substr(0, e.out.find("per stage:"));
  for (int i = 0; i < 6; ++i) {
    EXPECT_NE(origin.find("shape[car-0" + std::to_string(i) + "]: content_sha256"), std::string::npos) << e.out;
  }
  std::istringstream lines(e.out.substr(origin.size()));
  std::string line;
  int long_lists = 0;
  while (std::getline(lines, line)) {
    std::size_t hashes = 0;
    for (std::size_t at = line.find("content_sha256"); at != std::string::npos; at = line.find("content_sha256", at + 1)) ++hashes;
    EXPECT_LE(hashes, 4u) << line;
    long_lists += line.find("more, listed at the origin)") != std::string::npos;
  }
  EXPECT_GT(long_lists, 0) << e.out;
  EXPECT_NE(e.out.find("abstract[car-03]: input segmentation changed; input shape changed (because shape[car-03]: "),
            std::string::npos)
      << e.out;
}

TEST(SweepCache, a_sweep_over_deformers_segments_abstracts_and_clusters_once) {
  TempDir dir;
  write_file(dir / "p.yaml", cache_pipeline({}));
  write_file(dir / "s.yaml",
             "version: 1\nname: deformers\npipeline: p.yaml\ngrid:\n  stages.deform.plugin: [arap, influence, fem]\n");
  // No cache named anywhere: the sweep's runs share <out>/cache.
  const CommandResult r = run_command("env -u COHANDLE_CACHE_DIR '" + std::string(COHANDLE_EXE) +
                                          "' sweep s.yaml --out runs --jobs 1 --threads 2 --quiet",
                                      dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_TRUE(fs::exists(dir.path() / "runs" / "cache" / "segment"));
  std::map<std::string, int> computed;
  int runs = 0;
  for (const auto& e : fs::directory_iterator(dir.path() / "runs")) {
    if (!fs::exists(e.path() / "results.json")) continue;
    ++runs;
    for (const auto& [stage, cached] : cached_flags(read_json(e.path() / "results.json"))) computed[stage] += cached ? 0 : 1;
  }
  EXPECT_EQ(runs, 3);
  EXPECT_EQ(computed["segment"], 1);
  EXPECT_EQ(computed["abstract"], 1);
  EXPECT_EQ(computed["cluster"], 1);
  EXPECT_EQ(computed["learn"], 1);
  EXPECT_EQ(computed["propagate"], 1);
  EXPECT_EQ(computed["deform"], 3);
}

TEST(SweepCache, no_cache_is_passed_to_every_run) {
  TempDir dir;
  write_file(dir / "p.yaml", cache_pipeline({}));
  write_file(dir / "s.yaml", "version: 1\nname: one\npipeline: p.yaml\ngrid:\n  stages.deform.plugin: [arap]\n");
  const CommandResult r = run_cohandle("sweep s.yaml --out runs --no-cache --quiet", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_FALSE(fs::exists(dir.path() / "runs" / "cache"));
}

TEST(Explain, refuses_a_folder_that_is_not_a_run) {
  TempDir dir;
  fs::create_directories(dir.path() / "empty");
  write_file(dir / "p.yaml", cache_pipeline({}));
  ASSERT_FALSE(run_cached(dir.path(), "p.yaml", "a", dir / "cache").empty());
  const CommandResult r = run_cohandle("explain a empty", dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a run folder"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("empty"), std::string::npos) << r.err;
  const CommandResult same = run_cohandle("explain a a", dir.path().string());
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_NE(same.out.find("same keys"), std::string::npos) << same.out;
}

TEST(CacheCommand, info_lists_entries_per_stage_and_clear_empties_it) {
  TempDir dir;
  write_file(dir / "p.yaml", cache_pipeline({}));
  ASSERT_FALSE(run_cached(dir.path(), "p.yaml", "a", dir / "cache").empty());
  const CommandResult info = run_cohandle("cache info cache --json", dir.path().string());
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const nlohmann::json j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["stages"]["abstract"]["entries"], 4);
  EXPECT_EQ(j["stages"]["segment"]["entries"], 1);
  EXPECT_EQ(j["stages"]["deform"]["entries"], 1);
  EXPECT_GT(j["bytes"].get<long long>(), 0);
  // One byte less than everything: the least recently used entry goes, the others stay.
  const CommandResult prune = run_cohandle("cache prune cache --max-size " + std::to_string(j["bytes"].get<long long>() - 1),
                                           dir.path().string());
  ASSERT_EQ(prune.exit_code, 0) << prune.err;
  EXPECT_NE(prune.out.find("least recently used first"), std::string::npos) << prune.out;
  const nlohmann::json pruned = nlohmann::json::parse(run_cohandle("cache info cache --json", dir.path().string()).out);
  EXPECT_LT(pruned["bytes"].get<long long>(), j["bytes"].get<long long>());
  EXPECT_GT(pruned["entries"].get<int>(), 0);
  EXPECT_EQ(run_cohandle("cache prune cache --max-size lots", dir.path().string()).exit_code, 2);
  const CommandResult clear = run_cohandle("cache clear cache", dir.path().string());
  ASSERT_EQ(clear.exit_code, 0) << clear.err;
  EXPECT_NE(clear.out.find("removed " + std::to_string(pruned["entries"].get<int>()) + " entries"), std::string::npos)
      << clear.out;
  const nlohmann::json after = nlohmann::json::parse(run_cohandle("cache info cache --json", dir.path().string()).out);
  EXPECT_EQ(after["entries"], 0);
}
