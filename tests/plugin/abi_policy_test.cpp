// The plugin ABI policy (docs/plugins.md, "ABI rules") on real libraries whose manifests claim
// other versions: same major and an older or equal minor loads, anything else is refused with a
// reason naming both versions and what to rebuild.
#include <memory>

#include <gtest/gtest.h>

#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/segmenter.h"
#include "cohandle/version.h"
#include "plugin/plugin_test_support.h"
#include "support/test_support.h"

using namespace cohandle;
using cohandle::test::fixture_dir;
using cohandle::test::fixture_library;

namespace {

std::string abi_text(int major, int minor) { return std::to_string(major) + "." + std::to_string(minor); }
const std::string kHostAbi = abi_text(COHANDLE_PLUGIN_ABI_MAJOR, COHANDLE_PLUGIN_ABI_MINOR);

PluginHost::Options options_for(const std::string& fixture) {
  PluginHost::Options o;
  o.search_path = {fixture_dir(fixture)};
  o.scan_timeout_seconds = 5.0;
  return o;
}

std::string only_reason(const PluginHost& host) {
  EXPECT_TRUE(host.plugins().empty());
  if (host.broken().size() != 1) {
    ADD_FAILURE() << "expected one broken library, found " << host.broken().size();
    return {};
  }
  return host.broken()[0].reason;
}

}  // namespace

TEST(AbiPolicy, loads_a_plugin_built_against_an_older_minor_and_runs_its_stage) {
  PluginHost host(options_for("abi_older_minor"));
  ASSERT_TRUE(host.broken().empty()) << host.broken()[0].reason;
  const PluginInfo* plugin = host.find_plugin_by_name("test-abi-older-minor");
  ASSERT_NE(plugin, nullptr);
  EXPECT_EQ(plugin->abi_major, COHANDLE_PLUGIN_ABI_MAJOR);
  EXPECT_LE(plugin->abi_minor, COHANDLE_PLUGIN_ABI_MINOR);
  if (COHANDLE_PLUGIN_ABI_MINOR > 0) {
    EXPECT_LT(plugin->abi_minor, COHANDLE_PLUGIN_ABI_MINOR);
  }
  auto seg = std::dynamic_pointer_cast<Segmenter>(host.create(StageKind::Segment, "test-older-segmenter", nullptr));
  ASSERT_NE(seg, nullptr);
  Segmentation s = seg->segment(test::two_square_collection(), StageContext{});
  EXPECT_EQ(s.segment_names, std::vector<std::string>{"older"});
  EXPECT_EQ(s.shapes.size(), 2u);
}

TEST(AbiPolicy, refuses_a_newer_minor_naming_both_versions_and_the_plugin_to_rebuild) {
  PluginHost host(options_for("abi_minor"));
  const std::string reason = only_reason(host);
  EXPECT_NE(reason.find("plugin ABI " + abi_text(COHANDLE_PLUGIN_ABI_MAJOR, COHANDLE_PLUGIN_ABI_MINOR + 1)),
            std::string::npos)
      << reason;
  EXPECT_NE(reason.find("newer than this host's " + kHostAbi), std::string::npos) << reason;
  EXPECT_NE(reason.find("rebuild the plugin ('test-abi-minor')"), std::string::npos) << reason;
  EXPECT_NE(reason.find("this cohandle (" + version() + ", plugin ABI " + kHostAbi + ")"), std::string::npos)
      << reason;
  EXPECT_EQ(host.broken()[0].library_path, fixture_library("abi_minor"));
}

TEST(AbiPolicy, refuses_a_newer_major_without_trusting_the_rest_of_its_manifest) {
  PluginHost host(options_for("abi_major"));
  const std::string reason = only_reason(host);
  EXPECT_NE(reason.find("plugin ABI " + abi_text(COHANDLE_PLUGIN_ABI_MAJOR + 1, 0)), std::string::npos) << reason;
  EXPECT_NE(reason.find("this host supports " + kHostAbi), std::string::npos) << reason;
  EXPECT_NE(reason.find("major versions differ"), std::string::npos) << reason;
  // Across majors the name field may have moved, so the message does not quote it; the
  // broken entry names the library to rebuild.
  EXPECT_EQ(reason.find("test-abi-major"), std::string::npos) << reason;
  EXPECT_NE(reason.find("rebuild the plugin against the SDK of this cohandle"), std::string::npos) << reason;
  EXPECT_EQ(host.broken()[0].library_path, fixture_library("abi_major"));
}

TEST(AbiPolicy, refuses_an_older_major_even_with_a_high_minor) {
  PluginHost host(options_for("abi_older_major"));
  const std::string reason = only_reason(host);
  EXPECT_NE(reason.find("plugin ABI " + abi_text(COHANDLE_PLUGIN_ABI_MAJOR - 1, COHANDLE_PLUGIN_ABI_MINOR + 3)),
            std::string::npos)
      << reason;
  EXPECT_NE(reason.find("major versions differ"), std::string::npos) << reason;
  EXPECT_NE(reason.find("rebuild"), std::string::npos) << reason;
}

TEST(AbiPolicy, plugins_check_accepts_an_older_minor_and_refuses_the_others_with_exit_3) {
  auto ok = test::run_cohandle("plugins check '" + fixture_library("abi_older_minor") + "'");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("ok: "), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("plugin test-abi-older-minor 1.0.0"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("segment:test-older-segmenter"), std::string::npos) << ok.out;

  for (const char* fixture : {"abi_minor", "abi_major", "abi_older_major"}) {
    auto refused = test::run_cohandle("plugins check '" + fixture_library(fixture) + "'");
    EXPECT_EQ(refused.exit_code, 3) << fixture << ": " << refused.out << refused.err;
    EXPECT_NE(refused.err.find("broken: " + fixture_library(fixture)), std::string::npos) << refused.err;
    EXPECT_NE(refused.err.find("rebuild"), std::string::npos) << refused.err;
  }
}

TEST(AbiPolicy, plugins_check_of_a_missing_file_is_invalid_input) {
  test::TempDir dir;
  auto r = test::run_cohandle("plugins check '" + (dir / "libnothing.so") + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("libnothing.so"), std::string::npos) << r.err;
}
