// StageCache: entries stored and read back, corrupt / truncated / foreign entries detected and
// removed, concurrent writers of one key, keys, pruning.
#include "cohandle/cache/stage_cache.h"

#include <filesystem>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "cohandle/cache/cache_maintenance.h"
#include "cohandle/cache/sha256.h"
#include "cohandle/cache/stage_key.h"
#include "cohandle/error.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace cohandle;
using cohandle::test::TempDir;

namespace {

CacheEntry make_entry(const std::string& stage, int value) {
  CacheEntry e;
  e.stage = stage;
  e.key = make_stage_key({{"stage", stage}, {"params", {{"value", value}}}});
  e.payloads = {{"result.bin", std::string(1000, static_cast<char>('a' + value % 26))}, {"extra.txt", "figures"}};
  e.info = {{"seed_count", value}};
  e.seconds = 1.25;
  return e;
}

struct Warnings {
  std::vector<std::string> lines;
  std::function<void(const std::string&)> sink() {
    return [this](const std::string& l) { lines.push_back(l); };
  }
};

}  // namespace

TEST(Sha256, matches_the_standard_test_vector) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  Sha256 h;
  h.add("a", 1).add("bc", 2);
  EXPECT_EQ(h.hex(), sha256_hex("abc"));
}

TEST(StageKey, does_not_depend_on_the_order_components_were_written_in) {
  nlohmann::json a = nlohmann::json::parse(R"({"plugin":"gmm","params":{"k":3,"tol":0.1}})");
  nlohmann::json b = nlohmann::json::parse(R"({"params":{"tol":0.1,"k":3},"plugin":"gmm"})");
  EXPECT_EQ(make_stage_key(a).key, make_stage_key(b).key);
  b["params"]["tol"] = 0.2;
  EXPECT_NE(make_stage_key(a).key, make_stage_key(b).key);
  EXPECT_THROW(make_stage_key(nlohmann::json::array()), std::invalid_argument);
}

TEST(StageKey, a_shape_hash_follows_its_vertices_labels_and_id) {
  Shape s;
  s.id = "car-00";
  s.mesh.V = MatrixX3d::Random(5, 3);
  s.mesh.F.resize(1, 3);
  s.mesh.F << 0, 1, 2;
  s.mesh.labels = {"body"};
  const std::string h = shape_sha256(s);
  EXPECT_EQ(shape_sha256(s), h);
  Shape moved = s;
  moved.mesh.V(4, 2) += 1e-12;
  EXPECT_NE(shape_sha256(moved), h);
  Shape relabelled = s;
  relabelled.mesh.labels = {"wheel"};
  EXPECT_NE(shape_sha256(relabelled), h);
  Shape renamed = s;
  renamed.id = "car-01";
  EXPECT_NE(shape_sha256(renamed), h);
  renamed.source = "elsewhere.obj";  // where it was read from is not part of it
  renamed.id = s.id;
  EXPECT_EQ(shape_sha256(renamed), h);
}

TEST(StageCache, stores_and_reads_back_an_entry) {
  TempDir dir;
  Warnings w;
  StageCache cache(dir / "cache", w.sink());
  const CacheEntry e = make_entry("segment", 3);
  EXPECT_FALSE(cache.get("segment", e.key.key));
  cache.put(e);
  auto back = cache.get("segment", e.key.key);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->payloads, e.payloads);
  EXPECT_EQ(back->info, e.info);
  EXPECT_DOUBLE_EQ(back->seconds, 1.25);
  EXPECT_EQ(back->key.components, e.key.components);
  EXPECT_FALSE(back->created.empty());
  EXPECT_FALSE(cache.get("abstract", e.key.key)) << "stages are apart";
  const CacheStats st = cache.stats();
  EXPECT_EQ(st.hits, 1);
  EXPECT_EQ(st.misses, 2);
  EXPECT_EQ(st.stored, 1);
  EXPECT_TRUE(w.lines.empty());
  EXPECT_TRUE(fs::exists(fs::path(cache.entry_folder("segment", e.key.key)) / "entry.json"));
  EXPECT_EQ(fs::path(cache.entry_folder("segment", e.key.key)).parent_path().filename().string(), e.key.key.substr(0, 2));
}

TEST(StageCache, a_corrupt_payload_is_reported_removed_and_missed) {
  TempDir dir;
  Warnings w;
  StageCache cache(dir / "cache", w.sink());
  const CacheEntry e = make_entry("segment", 1);
  cache.put(e);
  const fs::path folder = cache.entry_folder("segment", e.key.key);
  std::string bytes = cohandle::test::read_file((folder / "result.bin").string());
  bytes[10] = 'Z';  // same size, other content
  cohandle::test::write_file((folder / "result.bin").string(), bytes);
  EXPECT_FALSE(cache.get("segment", e.key.key));
  ASSERT_EQ(w.lines.size(), 1u);
  EXPECT_NE(w.lines[0].find(folder.string()), std::string::npos) << w.lines[0];
  EXPECT_NE(w.lines[0].find("result.bin does not match its SHA-256"), std::string::npos) << w.lines[0];
  EXPECT_FALSE(fs::exists(folder));
  EXPECT_EQ(cache.stats().rejected, 1);
  cache.put(e);  // recomputed and stored again
  EXPECT_TRUE(cache.get("segment", e.key.key));
}

TEST(StageCache, a_truncated_payload_or_entry_json_is_detected) {
  TempDir dir;
  Warnings w;
  StageCache cache(dir / "cache", w.sink());
  const CacheEntry a = make_entry("cluster", 1), b = make_entry("cluster", 2);
  cache.put(a);
  cache.put(b);
  const fs::path fa = cache.entry_folder("cluster", a.key.key), fb = cache.entry_folder("cluster", b.key.key);
  cohandle::test::write_file((fa / "result.bin").string(), std::string(500, 'b'));
  const std::string entry_json = cohandle::test::read_file((fb / "entry.json").string());
  cohandle::test::write_file((fb / "entry.json").string(), entry_json.substr(0, entry_json.size() / 2));
  EXPECT_FALSE(cache.get("cluster", a.key.key));
  EXPECT_FALSE(cache.get("cluster", b.key.key));
  ASSERT_EQ(w.lines.size(), 2u);
  EXPECT_NE(w.lines[0].find("has 500 bytes, entry.json says 1000"), std::string::npos) << w.lines[0];
  EXPECT_NE(w.lines[1].find("not valid JSON"), std::string::npos) << w.lines[1];
  EXPECT_EQ(cache.stats().rejected, 2);
}

TEST(StageCache, an_entry_copied_under_another_key_is_foreign) {
  TempDir dir;
  Warnings w;
  StageCache cache(dir / "cache", w.sink());
  const CacheEntry a = make_entry("learn", 1), b = make_entry("learn", 2);
  cache.put(a);
  const fs::path target = cache.entry_folder("learn", b.key.key);
  fs::create_directories(target.parent_path());
  fs::copy(cache.entry_folder("learn", a.key.key), target, fs::copy_options::recursive);
  EXPECT_FALSE(cache.get("learn", b.key.key));
  ASSERT_EQ(w.lines.size(), 1u);
  EXPECT_NE(w.lines[0].find("foreign entry"), std::string::npos) << w.lines[0];
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(cache.get("learn", a.key.key)) << "the original is untouched";
}

TEST(StageCache, two_processes_storing_one_key_both_succeed) {
  TempDir dir;
  const CacheEntry e = make_entry("abstract", 7);
  // Each process stores the key many times over into its own fresh cache object, racing the other.
  pid_t child = fork();
  ASSERT_GE(child, 0);
  const int rounds = 50;
  auto race = [&] {
    int failures = 0;
    for (int i = 0; i < rounds; ++i) {
      StageCache cache(dir / "cache", [&](const std::string&) { ++failures; });
      cache.put(e);
      if (!cache.get("abstract", e.key.key)) ++failures;
      if (cache.stats().stored != 1) ++failures;
    }
    return failures;
  };
  if (child == 0) _exit(race() == 0 ? 0 : 1);
  const int failures = race();
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_EQ(failures, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  // No temporary folder is left behind, and the one entry reads back.
  int folders = 0;
  for (const auto& f : fs::directory_iterator(fs::path(dir / "cache") / "abstract" / e.key.key.substr(0, 2))) {
    (void)f;
    ++folders;
  }
  EXPECT_EQ(folders, 1);
}

TEST(CacheMaintenance, counts_clears_and_prunes_least_recently_used_first) {
  TempDir dir;
  StageCache cache(dir / "cache");
  std::vector<CacheEntry> entries;
  for (int i = 0; i < 4; ++i) {
    entries.push_back(make_entry(i < 3 ? "abstract" : "segment", i));
    cache.put(entries.back());
  }
  // Set the times of last use apart: entry 0 oldest ... entry 3 newest, then read entry 0.
  const auto now = fs::file_time_type::clock::now();
  for (int i = 0; i < 4; ++i) {
    fs::last_write_time(fs::path(cache.entry_folder(entries[i].stage, entries[i].key.key)) / "entry.json",
                        now - std::chrono::hours(10 - i));
  }
  ASSERT_TRUE(cache.get("abstract", entries[0].key.key));
  CacheUsage usage = cache_usage(dir / "cache");
  EXPECT_EQ(usage.entries, 4);
  ASSERT_EQ(usage.stages.size(), 2u);
  EXPECT_EQ(usage.stages[0].stage, "abstract");
  EXPECT_EQ(usage.stages[0].entries, 3);
  const std::uintmax_t per_entry = usage.bytes / 4;
  EXPECT_GT(per_entry, 1000u);
  const PruneSummary p = prune_cache(dir / "cache", usage.bytes - per_entry / 2);
  EXPECT_EQ(p.removed, 1);
  EXPECT_FALSE(fs::exists(cache.entry_folder("abstract", entries[1].key.key))) << "entry 1 is the least recently used";
  EXPECT_TRUE(fs::exists(cache.entry_folder("abstract", entries[0].key.key)));
  fs::create_directories(dir.path() / "cache" / "unrelated");
  cohandle::test::write_file(dir / "cache/unrelated/keep.txt", "not an entry");
  EXPECT_EQ(clear_cache(dir / "cache"), 3);
  EXPECT_EQ(cache_usage(dir / "cache").entries, 0);
  EXPECT_TRUE(fs::exists(dir / "cache/unrelated/keep.txt")) << "only entries are removed";
  EXPECT_EQ(parse_size("500M"), 500u * 1024 * 1024);
  EXPECT_EQ(parse_size("2GiB"), 2ull * 1024 * 1024 * 1024);
  EXPECT_EQ(parse_size("123"), 123u);
  EXPECT_THROW(parse_size("lots"), InputError);
}

TEST(CacheFolder, follows_option_then_environment_then_xdg_then_home) {
  const char* saved_env = std::getenv("COHANDLE_CACHE_DIR");
  const std::string saved = saved_env ? saved_env : "";
  setenv("COHANDLE_CACHE_DIR", "/tmp/from-env", 1);
  EXPECT_EQ(resolve_cache_folder("/tmp/opt", false), "/tmp/opt");
  EXPECT_EQ(resolve_cache_folder("/tmp/opt", true), "");
  EXPECT_EQ(resolve_cache_folder("off", false), "");
  EXPECT_EQ(resolve_cache_folder("", false), "/tmp/from-env");
  setenv("COHANDLE_CACHE_DIR", "off", 1);
  EXPECT_EQ(resolve_cache_folder("", false), "");
  unsetenv("COHANDLE_CACHE_DIR");
  setenv("XDG_CACHE_HOME", "/tmp/xdg", 1);
  EXPECT_EQ(resolve_cache_folder("", false), "/tmp/xdg/cohandle");
  unsetenv("XDG_CACHE_HOME");
  if (saved_env) setenv("COHANDLE_CACHE_DIR", saved.c_str(), 1);
}

TEST(StageCache, a_folder_that_cannot_be_written_is_one_warning_and_no_exception) {
  TempDir dir;
  cohandle::test::write_file(dir / "file", "a file where the cache folder should be");
  Warnings w;
  StageCache cache(dir / "file/cache", w.sink());
  for (int i = 0; i < 3; ++i) EXPECT_NO_THROW(cache.put(make_entry("segment", i)));
  EXPECT_EQ(cache.stats().write_failures, 3);
  EXPECT_EQ(cache.stats().stored, 0);
  ASSERT_EQ(w.lines.size(), 1u);
  EXPECT_NE(w.lines[0].find("cannot be written"), std::string::npos) << w.lines[0];
  EXPECT_FALSE(cache.get("segment", make_entry("segment", 0).key.key));
}
