#include <gtest/gtest.h>

#include "cohandle/pipeline/diagnostics.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/sweep/sweep.h"
#include "support/plugin_stages.h"
#include "support/test_support.h"

using namespace cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

PluginHost& host() { return cohandle::test::build_plugin_host(); }

const char* kPipeline =
    "version: 1\n"
    "name: p\n"
    "seed: 7\n"
    "collection: { generate: cars, count: 4, seed: 1 }\n"
    "stages:\n"
    "  segment:  { plugin: given-labels }\n"
    "  abstract: { plugin: primitive-fit }\n"
    "  cluster:  { plugin: constrained-mean-shift }\n";

// Loads `sweep_yaml` (beside the pipeline above, as p.yaml) and returns the error text, with
// the temp folder replaced by "DIR" ("" when it loads).
std::string sweep_errors(const std::string& sweep_yaml, Sweep* out = nullptr) {
  TempDir dir;
  write_file(dir / "p.yaml", kPipeline);
  write_file(dir / "s.yaml", sweep_yaml);
  try {
    Sweep s = load_sweep(dir / "s.yaml", host());
    if (out) *out = s;
    return "";
  } catch (const InputError& e) {
    std::string text = e.what();
    const std::string d = dir.path().string();
    for (std::size_t at; (at = text.find(d)) != std::string::npos;) text.replace(at, d.size(), "DIR");
    return text;
  }
}

const char* kHead = "version: 1\nname: s\npipeline: p.yaml\n";

}  // namespace

TEST(LoadSweep, grid_expands_first_key_slowest_with_stable_folders) {
  Sweep s;
  ASSERT_EQ(sweep_errors(std::string(kHead) +
                             "grid:\n"
                             "  stages.cluster.plugin: [constrained-mean-shift, gmm, hausdorff-mean-shift]\n"
                             "  collection.count: [4, 5]\n",
                         &s),
            "");
  EXPECT_EQ(s.name, "s");
  ASSERT_EQ(s.runs.size(), 6u);
  EXPECT_EQ(s.points, 6);
  EXPECT_EQ(s.keys, (std::vector<std::string>{"stages.cluster.plugin", "collection.count"}));
  const std::vector<std::pair<std::string, int>> expected = {{"constrained-mean-shift", 4}, {"constrained-mean-shift", 5},
                                                             {"gmm", 4}, {"gmm", 5},
                                                             {"hausdorff-mean-shift", 4}, {"hausdorff-mean-shift", 5}};
  for (std::size_t i = 0; i < s.runs.size(); ++i) {
    const SweepRun& r = s.runs[i];
    EXPECT_EQ(r.index, static_cast<int>(i));
    EXPECT_EQ(r.values["stages.cluster.plugin"], expected[i].first);
    EXPECT_EQ(r.values["collection.count"], expected[i].second);
    EXPECT_EQ(r.seed, 7u);  // the pipeline's own seed, as no repeat asks for others
    EXPECT_EQ(r.folder, run_folder_name(static_cast<int>(i), 6, r.overrides));
    EXPECT_EQ(r.folder.substr(0, 4), "00" + std::to_string(i) + "-");
  }
  // The same file gives the same folders; a reordered grid gives the same hashes.
  Sweep again;
  ASSERT_EQ(sweep_errors(std::string(kHead) +
                             "grid:\n"
                             "  collection.count: [4, 5]\n"
                             "  stages.cluster.plugin: [constrained-mean-shift, gmm, hausdorff-mean-shift]\n",
                         &again),
            "");
  std::set<std::string> hashes_a, hashes_b;
  for (const auto& r : s.runs) hashes_a.insert(r.folder.substr(4));
  for (const auto& r : again.runs) hashes_b.insert(r.folder.substr(4));
  EXPECT_EQ(hashes_a, hashes_b);
  EXPECT_EQ(hashes_a.size(), 6u);
  EXPECT_EQ(again.runs[1].values["stages.cluster.plugin"], "gmm");
}

TEST(LoadSweep, overrides_hash_is_order_free_and_fixed) {
  const std::vector<Override> a = {{"collection.count", 5}, {"stages.cluster.plugin", "gmm"}};
  const std::vector<Override> b = {{"stages.cluster.plugin", "gmm"}, {"collection.count", 5}};
  EXPECT_EQ(overrides_hash(a), overrides_hash(b));
  EXPECT_NE(overrides_hash(a), overrides_hash({{"collection.count", 6}, {"stages.cluster.plugin", "gmm"}}));
  // The hash is part of folder names that --resume looks for: it must not change between versions.
  EXPECT_EQ(overrides_hash({{"collection.count", 5}}), "8d2ccadc");
  EXPECT_EQ(overrides_hash(a).size(), 8u);
  EXPECT_EQ(run_folder_name(3, 12, a), "003-" + overrides_hash(a));
  EXPECT_EQ(run_folder_name(42, 5000, a), "0042-" + overrides_hash(a));
}

TEST(LoadSweep, expand_grid_is_nested_loops) {
  auto points = expand_grid({{"a", {1, 2}}, {"b", {"x", "y", "z"}}});
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[0], (std::vector<Override>{{"a", 1}, {"b", "x"}}));
  EXPECT_EQ(points[2], (std::vector<Override>{{"a", 1}, {"b", "z"}}));
  EXPECT_EQ(points[3], (std::vector<Override>{{"a", 2}, {"b", "x"}}));
  EXPECT_TRUE(expand_grid({}).empty());
}

TEST(LoadSweep, repeat_runs_each_point_over_consecutive_seeds) {
  Sweep s;
  ASSERT_EQ(sweep_errors(std::string(kHead) + "repeat: 3\ngrid: { collection.count: [4, 5] }\n", &s), "");
  ASSERT_EQ(s.runs.size(), 6u);
  EXPECT_EQ(s.points, 2);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(s.runs[i].point, static_cast<int>(i / 3));
    EXPECT_EQ(s.runs[i].repeat, static_cast<int>(i % 3));
    EXPECT_EQ(s.runs[i].seed, 7u + i % 3);
    EXPECT_EQ(s.runs[i].overrides.back(), (Override{"seed", 7 + static_cast<int>(i % 3)}));
  }
  EXPECT_NE(s.runs[0].folder.substr(4), s.runs[1].folder.substr(4));
  EXPECT_NE(s.runs[0].pipeline_hash, s.runs[1].pipeline_hash);
}

TEST(LoadSweep, set_and_listed_points) {
  Sweep s;
  ASSERT_EQ(sweep_errors(std::string(kHead) +
                             "set: { output.segments: false, collection.count: 4 }\n"
                             "grid: { stages.cluster.plugin: [gmm] }\n"
                             "points:\n"
                             "  - { stages.cluster.plugin: constrained-mean-shift, collection.count: 5 }\n",
                         &s),
            "");
  ASSERT_EQ(s.runs.size(), 2u);
  EXPECT_EQ(s.keys, (std::vector<std::string>{"stages.cluster.plugin", "collection.count"}));
  // The grid point takes `set`; the listed point's own count replaces set's.
  EXPECT_EQ(s.runs[0].set_arguments(),
            (std::vector<std::string>{"output.segments=false", "collection.count=4", "stages.cluster.plugin=\"gmm\""}));
  EXPECT_EQ(s.runs[1].set_arguments(), (std::vector<std::string>{"output.segments=false",
                                                                 "stages.cluster.plugin=\"constrained-mean-shift\"",
                                                                 "collection.count=5"}));
}

TEST(LoadSweep, unknown_key_gets_location_and_suggestion) {
  std::string e = sweep_errors(std::string(kHead) + "grid: { collection.count: [4] }\nrepaet: 2\n");
  EXPECT_NE(e.find("DIR/s.yaml:5:1: error: repaet: unknown key (did you mean 'repeat'?)"), std::string::npos) << e;
}

TEST(LoadSweep, grid_value_the_pipeline_rejects_is_reported_at_the_value) {
  std::string e = sweep_errors(std::string(kHead) +
                               "grid:\n"
                               "  stages.cluster.plugin: [gmm, gmn]\n"
                               "  collection.count: [4, 5]\n");
  // Reported once, at the value, though two points use it; with the pipeline's own message.
  EXPECT_NE(e.find("DIR/s.yaml:5:32: error: grid.stages.cluster.plugin[1]: the pipeline rejects this: "
                   "stages.cluster.plugin: no cluster stage named 'gmn' (did you mean 'gmm'?)"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find("s.yaml:5:32"), e.rfind("s.yaml:5:32")) << e;
  EXPECT_NE(e.find("  stages.cluster.plugin: [gmm, gmn]\n                                 ^"), std::string::npos) << e;
  // An out-of-range value names the bound.
  e = sweep_errors(std::string(kHead) + "grid:\n  collection.count: [4, 0]\n");
  EXPECT_NE(e.find("s.yaml:5:25: error: grid.collection.count[1]: the pipeline rejects this: collection.count: "
                   "expected an integer in [1, 100000], got 0"),
            std::string::npos)
      << e;
}

TEST(LoadSweep, key_path_the_pipeline_lacks_is_reported_at_the_key) {
  std::string e = sweep_errors(std::string(kHead) + "grid:\n  collection.cuont: [4, 5]\n");
  EXPECT_NE(e.find("s.yaml:5:3: error: grid.collection.cuont: the pipeline rejects this: collection.cuont: unknown "
                   "key (did you mean 'count'?)"),
            std::string::npos)
      << e;
  e = sweep_errors(std::string(kHead) + "grid:\n  stages.cluster.params.bandwith: [0.1]\n");
  EXPECT_NE(e.find("s.yaml:5:3: error: grid.stages.cluster.params.bandwith:"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean"), std::string::npos) << e;
}

TEST(LoadSweep, sweep_file_problems_are_all_reported) {
  std::string e = sweep_errors("version: 2\npipeline: missing.yaml\nrepeat: 0\n"
                               "grid:\n  collection.count: []\n  output.dir: [a, b]\n  collection.seed: [1, 1]\n");
  EXPECT_NE(e.find("s.yaml:1:10: error: version: unsupported sweep version 2"), std::string::npos) << e;
  EXPECT_NE(e.find("s.yaml:2:11: error: pipeline: no pipeline file DIR/missing.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("s.yaml:3:9: error: repeat: expected an integer in [1, 1000]"), std::string::npos) << e;
  EXPECT_NE(e.find("s.yaml:5:21: error: grid.collection.count: the list is empty"), std::string::npos) << e;
  EXPECT_NE(e.find("s.yaml:6:3: error: grid.output.dir: the sweep chooses each run's folder"), std::string::npos) << e;
  EXPECT_NE(e.find("s.yaml:7:24: error: grid.collection.seed[1]: 1 is listed twice"), std::string::npos) << e;
}

TEST(LoadSweep, nothing_to_sweep_and_duplicate_points) {
  EXPECT_NE(sweep_errors(kHead).find("nothing to sweep: add 'grid:'"), std::string::npos);
  std::string e = sweep_errors(std::string(kHead) + "grid: { collection.count: [4, 5] }\n"
                                                    "points:\n  - { collection.count: 5 }\n");
  EXPECT_NE(e.find("s.yaml:6:5: error: points[0]: point 2 has the same values as point 1 (collection.count=5)"),
            std::string::npos)
      << e;
  EXPECT_NE(sweep_errors(std::string(kHead) + "grid: { collection.count: 5 }\n").find("expected a list of values"),
            std::string::npos);
  e = sweep_errors(std::string(kHead) + "set: { collection.count: 4 }\ngrid: { collection.count: [4, 5] }\n");
  EXPECT_NE(e.find("s.yaml:5:9: error: grid.collection.count: also set under 'set:'"), std::string::npos) << e;
}

TEST(LoadSweep, broken_base_pipeline_is_reported_once_in_its_file) {
  TempDir dir;
  write_file(dir / "p.yaml", std::string(kPipeline) + "outptu: {}\n");
  write_file(dir / "s.yaml", std::string(kHead) + "grid: { collection.count: [4, 5, 6] }\n");
  try {
    load_sweep(dir / "s.yaml", host());
    FAIL() << "expected an error";
  } catch (const PipelineError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what();
    EXPECT_EQ(e.diagnostics()[0].where.file, dir / "p.yaml");
    EXPECT_EQ(e.diagnostics()[0].where.line, 9);
  }
}

TEST(LoadSweep, empty_or_missing_file) {
  EXPECT_NE(sweep_errors("# nothing\n").find("the sweep file is empty"), std::string::npos);
  EXPECT_THROW(load_sweep("/nonexistent/s.yaml", host()), InputError);
}
