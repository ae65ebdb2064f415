// cohandle run with a stage cache: a repeated run loads every stage and writes the same bytes; a
// change recomputes the stages it touches and no others; results do not depend on threads.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cache_runs.h"

namespace fs = std::filesystem;
using namespace cohandle::test;

TEST(RunCache, a_second_run_loads_every_stage_and_writes_the_same_products) {
  TempDir dir;
  write_file(dir / "p.yaml", cache_pipeline({}));
  const nlohmann::json first = run_cached(dir.path(), "p.yaml", "a", dir / "cache");
  const nlohmann::json second = run_cached(dir.path(), "p.yaml", "b", dir / "cache");
  ASSERT_FALSE(first.empty());
  ASSERT_FALSE(second.empty());
  for (const auto& [stage, cached] : cached_flags(first)) EXPECT_FALSE(cached) << stage;
  const auto flags = cached_flags(second);
  for (const char* stage : {"segment", "abstract", "cluster", "learn", "propagate", "deform"}) {
    ASSERT_TRUE(flags.count(stage)) << stage;
    EXPECT_TRUE(flags.at(stage)) << stage;
    EXPECT_TRUE(stage_entry(second, stage).contains("computed_seconds")) << stage;
  }
  EXPECT_EQ(untimed_metrics(first), untimed_metrics(second));
  // Timings of the original computation come back with the result.
  EXPECT_EQ(first["metrics"]["cluster.seconds"], second["metrics"]["cluster.seconds"]);
  EXPECT_EQ(first["metrics"]["deform.precompute_seconds"], second["metrics"]["deform.precompute_seconds"]);
  EXPECT_EQ(stage_entry(first, "cluster")["key"], stage_entry(second, "cluster")["key"]);
  const auto a = product_files(dir.path() / "a"), b = product_files(dir.path() / "b");
  EXPECT_EQ(a.size(), b.size());
  for (const char* file : {"segmentation.json", "clustering.json", "handles.json", "edits/0-car-01/edit_plan.json",
                           "edits/0-car-01/deformed.obj", "edits/0-car-01/deform.json", "abstractions/car-02.obj",
                           "co-constrained/car-00.obj", "segments/car-03/body.obj"}) {
    ASSERT_TRUE(a.count(file)) << file;
    EXPECT_TRUE(a.at(file) == b.at(file)) << file << " differs";
  }
  EXPECT_TRUE(a == b) << "every product is byte-identical";
  EXPECT_EQ(second["cache"]["misses"], 0);
  EXPECT_GT(second["cache"]["hits"].get<int>(), 0);
  EXPECT_EQ(second["stderr"], "") << "no warning on a clean cache";
  // keys.json records the keys of every item, the shapes first.
  const nlohmann::json keys = read_json(dir.path() / "b" / "keys.json");
  ASSERT_GT(keys["items"].size(), 4u);
  EXPECT_EQ(keys["items"][0]["item"], "shape[car-00]");
}

TEST(RunCache, a_change_of_deformer_recomputes_only_deform) {
  TempDir dir;
  CachePipeline p;
  write_file(dir / "arap.yaml", cache_pipeline(p));
  p.deformer = "influence";
  write_file(dir / "influence.yaml", cache_pipeline(p));
  ASSERT_FALSE(run_cached(dir.path(), "arap.yaml", "a", dir / "cache").empty());
  const nlohmann::json r = run_cached(dir.path(), "influence.yaml", "b", dir / "cache");
  const auto flags = cached_flags(r);
  for (const char* stage : {"segment", "abstract", "cluster", "learn", "propagate"}) EXPECT_TRUE(flags.at(stage)) << stage;
  EXPECT_FALSE(flags.at("deform"));
  EXPECT_EQ(stage_entry(r, "deform")["plugin"], "influence");

  const CommandResult e = run_cohandle("explain a b", dir.path().string());
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.out.find("deform[0-car-01]: plugin arap -> influence"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("cluster: same"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("segment: same"), std::string::npos) << e.out;
}

TEST(RunCache, a_clusterer_parameter_recomputes_cluster_and_what_follows_only) {
  TempDir dir;
  CachePipeline p;
  p.cluster_params = "{ bandwidth: 0.1 }";
  write_file(dir / "a.yaml", cache_pipeline(p));
  p.cluster_params = "{ bandwidth: 0.2 }";
  write_file(dir / "b.yaml", cache_pipeline(p));
  ASSERT_FALSE(run_cached(dir.path(), "a.yaml", "a", dir / "cache").empty());
  const nlohmann::json r = run_cached(dir.path(), "b.yaml", "b", dir / "cache");
  const auto flags = cached_flags(r);
  EXPECT_TRUE(flags.at("segment"));
  EXPECT_TRUE(flags.at("abstract"));
  for (const char* stage : {"cluster", "learn", "propagate", "deform"}) EXPECT_FALSE(flags.at(stage)) << stage;

  const CommandResult e = run_cohandle("explain a b", dir.path().string());
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.out.find("cluster: params.bandwidth 0.1 -> 0.2"), std::string::npos) << e.out;
  // Downstream keys are traced back to the clusterer's parameter, not listed as causes of their own.
  EXPECT_NE(e.out.find("learn: input cluster changed (because cluster: params.bandwidth 0.1 -> 0.2)"), std::string::npos)
      << e.out;
  EXPECT_NE(e.out.find("abstract: same (4 items)"), std::string::npos) << e.out;
}

TEST(RunCache, results_do_not_depend_on_threads_and_keys_ignore_them) {
  TempDir dir;
  write_file(dir / "p.yaml", cache_pipeline({}));
  const nlohmann::json one = run_cached(dir.path(), "p.yaml", "t1", dir / "cache1", "--threads 1");
  const nlohmann::json two = run_cached(dir.path(), "p.yaml", "t2", dir / "cache2", "--threads 2");
  EXPECT_EQ(untimed_metrics(one), untimed_metrics(two));
  // Two computations: the same bytes except the solvers' own timings in the plans and deform.json.
  EXPECT_TRUE(untimed_product_files(dir.path() / "t1") == untimed_product_files(dir.path() / "t2"));
  EXPECT_TRUE(read_file(dir / "t1/segmentation.json") == read_file(dir / "t2/segmentation.json"));
  EXPECT_TRUE(read_file(dir / "t1/handles.json") == read_file(dir / "t2/handles.json"));
  EXPECT_TRUE(read_file(dir / "t1/edits/0-car-01/deformed.obj") == read_file(dir / "t2/edits/0-car-01/deformed.obj"));
  EXPECT_EQ(read_file(dir / "t1/keys.json"), read_file(dir / "t2/keys.json"));
  // A run with 2 threads finds everything the 1-thread run stored.
  const nlohmann::json again = run_cached(dir.path(), "p.yaml", "t3", dir / "cache1", "--threads 2");
  for (const auto& [stage, cached] : cached_flags(again)) EXPECT_TRUE(cached) << stage;
  EXPECT_TRUE(product_files(dir.path() / "t1") == product_files(dir.path() / "t3"));
}

TEST(RunCache, a_corrupt_entry_is_reported_and_recomputed_with_the_same_results) {
  TempDir dir;
  write_file(dir / "p.yaml", cache_pipeline({}));
  const nlohmann::json first = run_cached(dir.path(), "p.yaml", "a", dir / "cache");
  // Flip a byte in the middle of the cluster entry's payload.
  const std::string key = stage_entry(first, "cluster")["key"];
  const fs::path entry = dir.path() / "cache" / "cluster" / key.substr(0, 2) / key;
  std::string bytes = read_file((entry / "result.cbor").string());
  ASSERT_GT(bytes.size(), 100u);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5a);
  write_file((entry / "result.cbor").string(), bytes);
  const nlohmann::json second = run_cached(dir.path(), "p.yaml", "b", dir / "cache");
  const std::string err = second["stderr"];
  EXPECT_NE(err.find("warning: cache entry " + entry.string()), std::string::npos) << err;
  EXPECT_NE(err.find("does not match its SHA-256"), std::string::npos) << err;
  const auto flags = cached_flags(second);
  EXPECT_FALSE(flags.at("cluster"));
  EXPECT_TRUE(flags.at("segment"));
  EXPECT_TRUE(flags.at("learn")) << "the recomputed clustering has the same key, so learn's entry still serves";
  EXPECT_EQ(second["cache"]["rejected"], 1);
  EXPECT_EQ(untimed_metrics(first), untimed_metrics(second));
  EXPECT_TRUE(product_files(dir.path() / "a") == product_files(dir.path() / "b"));
  // The recomputed entry was stored again: a third run loads everything, silently.
  const nlohmann::json third = run_cached(dir.path(), "p.yaml", "c", dir / "cache");
  for (const auto& [stage, cached] : cached_flags(third)) EXPECT_TRUE(cached) << stage;
  EXPECT_EQ(third["stderr"], "");
}

TEST(RunCache, no_cache_computes_everything_and_writes_no_cache) {
  TempDir dir;
  write_file(dir / "p.yaml", cache_pipeline({}));
  const CommandResult r = run_cohandle("run p.yaml --quiet --out a --no-cache", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json results = read_json(dir.path() / "a" / "results.json");
  for (const auto& [stage, cached] : cached_flags(results)) EXPECT_FALSE(cached) << stage;
  EXPECT_TRUE(results["cache"].is_null());
  EXPECT_TRUE(fs::exists(dir.path() / "a" / "keys.json")) << "keys are recorded without a cache too";
  const CommandResult both = run_cohandle("run p.yaml --quiet --out b --no-cache --cache x", dir.path().string());
  EXPECT_EQ(both.exit_code, 2);
}

TEST(RunCache, output_cache_in_the_pipeline_names_the_folder_and_options_override_it) {
  TempDir dir;
  std::string text = cache_pipeline({});
  text.replace(text.find("output: { segments: true }"), std::string("output: { segments: true }").size(),
               "output: { segments: false, cache: from-pipeline }");
  write_file(dir / "p.yaml", text);
  // The tests' environment says COHANDLE_CACHE_DIR=off; the pipeline's key wins over it.
  CommandResult r = run_cohandle("run p.yaml --quiet --out a", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir.path() / "from-pipeline" / "segment"));
  EXPECT_EQ(read_json(dir.path() / "a" / "results.json")["cache"]["dir"], (dir.path() / "from-pipeline").string());
  EXPECT_NE(read_file(dir / "a/resolved.yaml").find("cache: \"" + (dir.path() / "from-pipeline").string() + "\""), std::string::npos);
  r = run_cohandle("run p.yaml --quiet --out b --no-cache", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(read_json(dir.path() / "b" / "results.json")["cache"].is_null());
  r = run_cohandle("run p.yaml --quiet --out c --cache other", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir.path() / "other" / "segment"));
  r = run_cohandle("run p.yaml --quiet --out d --set output.cache=off", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(read_json(dir.path() / "d" / "results.json")["cache"].is_null());
  r = run_cohandle("validate p.yaml --set 'output.cache=[1]'", dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("output.cache: expected a folder path or off"), std::string::npos) << r.err;
}
