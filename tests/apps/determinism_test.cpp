// Determinism of the editing applications: the same pipeline with the same seed writes
// byte-identical meshes, and the same edit plans, deformer figures and results.json once the
// timings are left out, with 1 and with 2 threads.
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace fs = std::filesystem;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

const char* kPipeline =
    "version: 1\n"
    "name: determinism\n"
    "seed: 3\n"
    "collection: { generate: cars, count: 5, seed: 2 }\n"
    "stages:\n"
    "  segment: { plugin: given-labels }\n"
    "  abstract: { plugin: primitive-fit }\n"
    "  cluster: { plugin: constrained-mean-shift }\n"
    "  propagate: { plugin: lp }\n"
    "  propagation: { constraints: ranges }\n"
    "  deform: { plugin: arap }\n"
    "semantic:\n"
    "  front-wheel.radius: \"wheel-front-left:radial r\"\n"
    "  body.length: \"body:+y sz\"\n"
    "output: { segments: false }\n"
    "tasks:\n"
    "  - semantic: { shape: car-01, set: { front-wheel.radius: \"+34%\", body.length: \"+15%\" } }\n"
    "  - co-deform: { shape: car-03, handle: \"wheel-front-left:radial\", set: { r: \"+20%\" } }\n"
    "  - style-transfer: { shape: car-02, target: { run: target } }\n";

const char* kTarget =
    "version: 1\n"
    "name: target\n"
    "collection: { generate: cars, count: 5, seed: 9 }\n"
    "stages:\n"
    "  segment: { plugin: given-labels }\n"
    "  abstract: { plugin: primitive-fit }\n"
    "  cluster: { plugin: constrained-mean-shift }\n"
    "output: { segments: false }\n";

// A JSON document without what measures time or names the run's folder or thread count.
nlohmann::json without_timings(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto& [key, value] : j.items()) {
      const bool timing = key.find("seconds") != std::string::npos;
      if (timing || key == "threads" || key == "pipeline_file" || key == "cache") continue;
      out[key] = without_timings(value);
    }
    return out;
  }
  if (j.is_array()) {
    for (auto& e : j) e = without_timings(e);
  }
  return j;
}

// Every file of a run folder, by relative path.
std::map<std::string, std::string> files_of(const fs::path& folder) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (entry.is_regular_file()) files[fs::relative(entry.path(), folder).string()] = read_file(entry.path().string());
  }
  return files;
}

}  // namespace

TEST(Determinism, the_editing_tasks_write_the_same_files_for_1_and_2_threads) {
  TempDir dir;
  write_file(dir / "target.yaml", kTarget);
  write_file(dir / "p.yaml", kPipeline);
  auto target = run_cohandle("run --quiet --out target target.yaml", dir.path().string());
  ASSERT_EQ(target.exit_code, 0) << target.err;
  auto one = run_cohandle("run --quiet --threads 1 --out one p.yaml", dir.path().string());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  auto two = run_cohandle("run --quiet --threads 2 --out two p.yaml", dir.path().string());
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const auto a = files_of(dir.path() / "one"), b = files_of(dir.path() / "two");
  ASSERT_EQ(a.size(), b.size());
  std::size_t meshes = 0;
  for (const auto& [name, content] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    const std::string extension = fs::path(name).extension().string();
    if (extension == ".json") {
      EXPECT_EQ(without_timings(nlohmann::json::parse(content)), without_timings(nlohmann::json::parse(b.at(name)))) << name;
    } else if (extension == ".obj" || extension == ".glb" || extension == ".ply") {
      EXPECT_TRUE(content == b.at(name)) << name << " differs between 1 and 2 threads";
      ++meshes;
    }
  }
  // The deformed models, originals and moved handles of 1 + 5 + 1 edits, and the abstractions.
  EXPECT_GE(meshes, 3u * 7u);
  EXPECT_TRUE(a.count("edits/1-car-03/co_deform.json"));
  EXPECT_TRUE(a.count("edits/2-car-02/style_transfer.json"));
}
