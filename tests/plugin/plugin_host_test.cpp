#include <filesystem>
#include <fstream>
#include <memory>

#include <gtest/gtest.h>

#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/segmenter.h"
#include "cohandle/version.h"
#include "plugin/plugin_test_support.h"
#include "support/build_paths.h"

using namespace cohandle;
using cohandle::test::fixture_dir;
using cohandle::test::fixture_library;

namespace {

const BrokenLibrary* broken_entry(const PluginHost& host, const std::string& needle) {
  for (const BrokenLibrary& b : host.broken()) {
    if (b.library_path.find(needle) != std::string::npos) return &b;
  }
  return nullptr;
}

std::string abi_text(int major, int minor) { return "ABI " + std::to_string(major) + "." + std::to_string(minor); }

PluginHost::Options options_for(std::vector<std::string> search_path, bool in_child = true) {
  PluginHost::Options o;
  o.search_path = std::move(search_path);
  o.scan_in_child = in_child;
  o.scan_timeout_seconds = 5.0;
  return o;
}

std::shared_ptr<Segmenter> make_segmenter(PluginHost& host, const nlohmann::json& params) {
  return std::dynamic_pointer_cast<Segmenter>(host.create(StageKind::Segment, "test-segmenter", params));
}

}  // namespace

// All broken cases and the good plugin on one search path, scanned in child processes.
TEST(PluginHost, reports_every_broken_library_and_still_finds_the_good_one) {
  test::ScratchDir scratch;
  std::ofstream(scratch.path() + "/libjunk.so") << "this is not an ELF file\n";

  PluginHost::Options options;
  for (const char* c : {"not_a_plugin", "abi_major", "abi_minor", "missing_symbol", "crash", "hang",
                        "register_throws", "bad_kind", "bad_schema", "exits", "good"}) {
    options.search_path.push_back(fixture_dir(c));
  }
  options.search_path.push_back(scratch.path());
  options.scan_timeout_seconds = 1.0;
  PluginHost host(options);

  ASSERT_EQ(host.plugins().size(), 1u);
  EXPECT_EQ(host.plugins()[0].name, "test-good");
  EXPECT_EQ(host.plugins()[0].version, "2.3.4");
  EXPECT_EQ(host.plugins()[0].library_path, fixture_library("good"));
  EXPECT_EQ(host.broken().size(), 11u);

  struct Expect {
    const char* library;
    std::vector<std::string> words;
  };
  const std::vector<Expect> expected = {
      {"/not_a_plugin/", {"not a cohandle plugin", "no symbol cohandle_plugin_manifest"}},
      {"/abi_major/",
       {abi_text(COHANDLE_PLUGIN_ABI_MAJOR + 1, 0), "supports " + std::to_string(COHANDLE_PLUGIN_ABI_MAJOR) + "." + std::to_string(COHANDLE_PLUGIN_ABI_MINOR), "rebuild"}},
      {"/abi_minor/",
       {abi_text(COHANDLE_PLUGIN_ABI_MAJOR, COHANDLE_PLUGIN_ABI_MINOR + 1), "newer", "rebuild", "SDK"}},
      {"/missing_symbol/", {"cannot be loaded", "undefined symbol", "cohandle_test_function_defined_nowhere"}},
      {"/crash/", {"crashed with SIGSEGV while being scanned"}},
      {"/hang/", {"hung while being scanned", "1 s"}},
      {"/register_throws/", {"test-register-throws", "could not register", "model file weights.bin not found"}},
      {"/bad_kind/", {"test-bad-kind", "slicer", "unknown stage kind 'slice'"}},
      {"/bad_schema/", {"test-bad-schema", "garbled", "invalid parameter schema"}},
      {"/exits/", {"exited with status 3 while being scanned"}},
      {"/libjunk.so", {"cannot be loaded"}},
  };
  for (const Expect& e : expected) {
    const BrokenLibrary* b = broken_entry(host, e.library);
    ASSERT_NE(b, nullptr) << e.library;
    for (const std::string& w : e.words) EXPECT_NE(b->reason.find(w), std::string::npos) << b->reason;
  }
}

TEST(PluginHost, reads_a_manifest_larger_than_a_pipe_buffer) {
  PluginHost host(options_for({fixture_dir("large")}));
  ASSERT_TRUE(host.broken().empty()) << host.broken()[0].reason;
  const StageInfo* stage = host.find_stage(StageKind::Segment, "large");
  ASSERT_NE(stage, nullptr);
  ASSERT_EQ(stage->schema.params.size(), 3000u);
  EXPECT_EQ(stage->schema.params.back().name, "parameter_2999");
}

TEST(PluginHost, scans_in_process_when_asked) {
  PluginHost host(options_for({fixture_dir("not_a_plugin"), fixture_dir("abi_major"), fixture_dir("missing_symbol"),
                               fixture_dir("register_throws"), fixture_dir("good")},
                              false));
  ASSERT_EQ(host.plugins().size(), 1u);
  ASSERT_EQ(host.broken().size(), 4u);
  EXPECT_NE(broken_entry(host, "/not_a_plugin/")->reason.find("no symbol"), std::string::npos);
  EXPECT_NE(broken_entry(host, "/abi_major/")->reason.find("rebuild"), std::string::npos);
  EXPECT_NE(broken_entry(host, "/missing_symbol/")->reason.find("undefined symbol"), std::string::npos);
  EXPECT_NE(broken_entry(host, "/register_throws/")->reason.find("weights.bin"), std::string::npos);
  EXPECT_NE(make_segmenter(host, {}), nullptr);
}

TEST(PluginHost, describes_the_stages_and_their_schema) {
  PluginHost host(options_for({fixture_dir("good")}));
  const StageInfo* stage = host.find_stage(StageKind::Segment, "test-segmenter");
  ASSERT_NE(stage, nullptr);
  EXPECT_EQ(stage->description, "one segment per shape");
  const ParamSpec* weight = stage->schema.find("weight");
  ASSERT_NE(weight, nullptr);
  EXPECT_EQ(weight->type, ParamType::Double);
  EXPECT_EQ(weight->max, 1.0);
  EXPECT_EQ(weight->unit, "fraction");
  EXPECT_EQ(host.find_plugin(StageKind::Segment, "test-segmenter")->name, "test-good");
  EXPECT_EQ(host.find_plugin_by_name("test-good")->abi_major, COHANDLE_PLUGIN_ABI_MAJOR);
  EXPECT_EQ(host.find_stage(StageKind::Abstract, "test-segmenter"), nullptr);
  EXPECT_EQ(host.stage_names(StageKind::Segment), std::vector<std::string>{"test-segmenter"});
  EXPECT_TRUE(host.stage_names(StageKind::Deform).empty());
}

TEST(PluginHost, creates_a_working_stage_with_defaults_filled_in) {
  PluginHost host(options_for({fixture_dir("good")}));
  std::shared_ptr<Segmenter> seg = make_segmenter(host, {{"segment_name", "body"}});
  ASSERT_NE(seg, nullptr);
  Segmentation s = seg->segment(test::two_square_collection(), StageContext{});
  EXPECT_EQ(s.segment_names, std::vector<std::string>{"body"});
  ASSERT_EQ(s.shapes.size(), 2u);
  EXPECT_EQ(s.shapes[1].shape_id, "b");
  EXPECT_EQ(s.shapes[1].face_segment, (std::vector<int>{0, 0}));

  // Null parameters mean "all defaults".
  std::shared_ptr<Segmenter> with_defaults = make_segmenter(host, nullptr);
  ASSERT_NE(with_defaults, nullptr);
  EXPECT_EQ(with_defaults->segment(test::two_square_collection(), StageContext{}).segment_names,
            std::vector<std::string>{"all"});
}

TEST(PluginHost, factory_exception_becomes_plugin_error_naming_plugin_and_stage) {
  PluginHost host(options_for({fixture_dir("good")}));
  try {
    host.create(StageKind::Segment, "test-segmenter", {{"fail_in_constructor", true}});
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "test-good");
    EXPECT_EQ(e.stage(), "test-segmenter");
    EXPECT_EQ(e.message(), "constructor failed on purpose");
  }
}

TEST(PluginHost, stage_exception_becomes_plugin_error_through_call_stage) {
  PluginHost host(options_for({fixture_dir("good")}));
  std::shared_ptr<Segmenter> seg = make_segmenter(host, {{"fail_in_segment", true}});
  ASSERT_NE(seg, nullptr);
  const Collection c = test::two_square_collection();
  try {
    call_stage("test-good", "test-segmenter", [&] { return seg->segment(c, StageContext{}); });
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "test-good");
    EXPECT_EQ(e.stage(), "test-segmenter");
    EXPECT_EQ(e.message(), "segment failed on purpose");
  }
}

TEST(PluginHost, input_error_from_a_plugin_passes_through_call_stage) {
  PluginHost host(options_for({fixture_dir("good")}));
  std::shared_ptr<Segmenter> seg = make_segmenter(host, {{"input_error_in_segment", true}});
  const Collection c = test::two_square_collection();
  EXPECT_THROW(call_stage("test-good", "test-segmenter", [&] { return seg->segment(c, StageContext{}); }),
               InputError);
}

TEST(PluginHost, stage_outlives_its_host) {
  std::shared_ptr<Segmenter> seg;
  {
    PluginHost host(options_for({fixture_dir("good")}));
    seg = make_segmenter(host, {{"segment_name", "kept"}});
  }
  ASSERT_NE(seg, nullptr);
  EXPECT_EQ(seg->segment(test::two_square_collection(), StageContext{}).segment_names,
            std::vector<std::string>{"kept"});
  seg.reset();
  // A new host reuses the library that is still loaded.
  PluginHost again(options_for({fixture_dir("good")}));
  EXPECT_NE(make_segmenter(again, {}), nullptr);
}

TEST(PluginHost, unknown_stage_is_a_plugin_error_listing_the_known_ones) {
  PluginHost host(options_for({fixture_dir("good")}));
  try {
    host.create(StageKind::Segment, "no-such-stage", {});
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(e.stage(), "no-such-stage");
    EXPECT_NE(e.message().find("test-segmenter"), std::string::npos) << e.what();
  }
  EXPECT_THROW(host.create(StageKind::Segment, "test-segmenter", nlohmann::json::array()), PluginError);
}

TEST(PluginHost, object_of_the_wrong_kind_is_a_plugin_error) {
  PluginHost host(options_for({fixture_dir("wrong_kind")}));
  ASSERT_NE(host.find_stage(StageKind::Abstract, "impostor"), nullptr);
  try {
    host.create(StageKind::Abstract, "impostor", {});
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "test-wrong-kind");
    EXPECT_NE(e.message().find("created a segment"), std::string::npos) << e.what();
  }
}

TEST(PluginHost, first_stage_on_the_search_path_wins_with_a_warning) {
  {
    PluginHost host(options_for({fixture_dir("good"), fixture_dir("shadow")}));
    EXPECT_EQ(host.plugins().size(), 2u);
    EXPECT_EQ(host.find_plugin(StageKind::Segment, "test-segmenter")->name, "test-good");
    ASSERT_EQ(host.warnings().size(), 1u);
    const std::string& w = host.warnings()[0];
    EXPECT_NE(w.find("segment:test-segmenter"), std::string::npos) << w;
    EXPECT_NE(w.find(fixture_library("good")), std::string::npos) << w;
    EXPECT_NE(w.find(fixture_library("shadow")), std::string::npos) << w;
  }
  {
    PluginHost host(options_for({fixture_dir("shadow"), fixture_dir("good")}));
    EXPECT_EQ(host.find_plugin(StageKind::Segment, "test-segmenter")->name, "test-shadow");
    std::shared_ptr<Segmenter> seg = make_segmenter(host, {});
    EXPECT_EQ(seg->segment(Collection{}, StageContext{}).segment_names, std::vector<std::string>{"shadow"});
  }
}

TEST(PluginHost, first_plugin_of_a_name_wins_with_a_warning) {
  PluginHost host(options_for({fixture_dir("good"), fixture_dir("same_name")}));
  ASSERT_EQ(host.plugins().size(), 1u);
  EXPECT_EQ(host.find_plugin_by_name("test-good")->version, "2.3.4");
  EXPECT_EQ(host.find_stage(StageKind::Segment, "other-segmenter"), nullptr);
  ASSERT_EQ(host.warnings().size(), 1u);
  EXPECT_NE(host.warnings()[0].find("plugin 'test-good'"), std::string::npos);
  EXPECT_NE(host.warnings()[0].find(fixture_library("same_name")), std::string::npos);
}

TEST(PluginHost, accepts_library_files_and_scans_each_file_once) {
  PluginHost host(options_for({fixture_library("good"), fixture_dir("good"), fixture_dir("missing-folder")}));
  EXPECT_EQ(host.plugins().size(), 1u);
  EXPECT_TRUE(host.broken().empty());
  EXPECT_TRUE(host.warnings().empty());
}

TEST(PluginHost, records_absolute_library_paths_for_relative_entries) {
  const std::string relative = std::filesystem::relative(fixture_dir("good")).string();
  ASSERT_FALSE(std::filesystem::path(relative).is_absolute());
  PluginHost host(options_for({relative}));
  ASSERT_EQ(host.plugins().size(), 1u);
  EXPECT_EQ(host.plugins()[0].library_path, fixture_library("good"));
}

TEST(PluginHost, rejects_invalid_options) {
  PluginHost::Options o = options_for({fixture_dir("good")});
  o.scan_timeout_seconds = 0.0;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("scan_timeout_seconds"), std::string::npos) << why;
  EXPECT_THROW(PluginHost host(o), std::invalid_argument);
  EXPECT_TRUE(options_for({}).is_valid(nullptr));
}

TEST(PluginHost, environment_variable_extends_the_search_path) {
  test::EnvGuard env("COHANDLE_PLUGIN_PATH", fixture_dir("good") + ":" + fixture_dir("same_name"));
  PluginHost host(options_for(plugin_search_path({fixture_dir("shadow")})));
  // --plugin-path comes first, so its stage shadows the environment's.
  EXPECT_EQ(host.find_plugin(StageKind::Segment, "test-segmenter")->name, "test-shadow");
  EXPECT_EQ(host.find_plugin_by_name("test-good")->version, "2.3.4");
  // The shipped plugins next to the executable are found too.
  EXPECT_NE(host.find_plugin(StageKind::Segment, "given-labels"), nullptr);
}

TEST(PluginHost, finds_the_shipped_given_labels_plugin) {
  PluginHost host(options_for({COHANDLE_BUILD_PLUGIN_DIR}));
  const PluginInfo* plugin = host.find_plugin(StageKind::Segment, "given-labels");
  ASSERT_NE(plugin, nullptr);
  EXPECT_EQ(plugin->name, "given-labels");
  EXPECT_NE(host.find_stage(StageKind::Segment, "given-labels")->schema.find("missing"), nullptr);
  auto seg = std::dynamic_pointer_cast<Segmenter>(host.create(StageKind::Segment, "given-labels", {}));
  ASSERT_NE(seg, nullptr);
  Segmentation s = seg->segment(test::two_square_collection({"wheel-left", "wheel-right"}), StageContext{});
  EXPECT_EQ(s.segment_names, (std::vector<std::string>{"wheel-left", "wheel-right"}));
  EXPECT_EQ(s.symmetric_pairs.size(), 1u);
  // Its InputError for unlabelled shapes keeps its type through call_stage.
  const Collection unlabelled = test::two_square_collection();
  EXPECT_THROW(call_stage(plugin->name, "given-labels", [&] { return seg->segment(unlabelled, StageContext{}); }),
               InputError);
}

TEST(ReadPluginManifest, returns_the_plugin_description_as_json) {
  nlohmann::json j = read_plugin_manifest(fixture_library("good"));
  EXPECT_EQ(j.at("name"), "test-good");
  EXPECT_EQ(j.at("stages").at(0).at("kind"), "segment");
  PluginInfo info = j.get<PluginInfo>();
  EXPECT_EQ(info.stages.at(0).schema.params.size(), 6u);
  EXPECT_EQ(nlohmann::json(info), j);
}

TEST(BrokenLibrary, converts_to_json) {
  nlohmann::json j = BrokenLibrary{"/p/libx.so", "not a cohandle plugin"};
  EXPECT_EQ(j, (nlohmann::json{{"library", "/p/libx.so"}, {"reason", "not a cohandle plugin"}}));
}

TEST(ReadPluginManifest, throws_plugin_error_for_a_library_without_manifest) {
  EXPECT_THROW(read_plugin_manifest(fixture_library("not_a_plugin")), PluginError);
  EXPECT_THROW(read_plugin_manifest(fixture_dir("good") + "/libmissing.so"), PluginError);
}
