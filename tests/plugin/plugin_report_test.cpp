#include <gtest/gtest.h>

#include "cohandle/plugin/plugin_report.h"
#include "plugin/plugin_test_support.h"

using namespace cohandle;
using cohandle::test::fixture_dir;
using cohandle::test::fixture_library;

namespace {

PluginHost::Options options_for(std::vector<std::string> search_path) {
  PluginHost::Options o;
  o.search_path = std::move(search_path);
  return o;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST(PluginReport, list_shows_plugins_broken_libraries_and_warnings) {
  PluginHost host(options_for({fixture_dir("good"), fixture_dir("not_a_plugin"), fixture_dir("shadow")}));
  const std::string text = format_plugin_list(host);
  EXPECT_TRUE(contains(text, "PLUGIN")) << text;
  EXPECT_TRUE(contains(text, "test-good")) << text;
  EXPECT_TRUE(contains(text, "2.3.4")) << text;
  EXPECT_TRUE(contains(text, "segment:test-segmenter")) << text;
  EXPECT_TRUE(contains(text, fixture_library("good"))) << text;
  EXPECT_TRUE(contains(text, "Broken libraries:\n  " + fixture_library("not_a_plugin"))) << text;
  EXPECT_TRUE(contains(text, "not a cohandle plugin")) << text;
  EXPECT_TRUE(contains(text, "Warnings:")) << text;
  EXPECT_FALSE(contains(text, " \n")) << "trailing blanks:\n" << text;
}

TEST(PluginReport, list_without_plugins_shows_where_it_looked) {
  PluginHost host(options_for({"/nonexistent/plugins"}));
  const std::string text = format_plugin_list(host);
  EXPECT_TRUE(contains(text, "No plugins found")) << text;
  EXPECT_TRUE(contains(text, "/nonexistent/plugins")) << text;
  EXPECT_FALSE(contains(text, "Broken")) << text;
}

TEST(PluginReport, inspect_shows_the_parameter_table) {
  PluginHost host(options_for({fixture_dir("good")}));
  const PluginInfo* plugin = host.find_plugin_by_name("test-good");
  ASSERT_NE(plugin, nullptr);
  const std::string text = format_plugin_inspect(*plugin);
  EXPECT_TRUE(contains(text, "Library:     " + fixture_library("good"))) << text;
  EXPECT_TRUE(contains(text, "Version:     2.3.4")) << text;
  EXPECT_TRUE(contains(text, "ABI:         " + std::to_string(plugin->abi_major) + "." +
                                 std::to_string(plugin->abi_minor))) << text;
  EXPECT_TRUE(contains(text, "A plugin for the tests")) << text;
  EXPECT_TRUE(contains(text, "Stage segment:test-segmenter")) << text;
  for (const char* column : {"NAME", "TYPE", "DEFAULT", "RANGE", "UNIT", "DOC"}) {
    EXPECT_TRUE(contains(text, column)) << column;
  }
  // The weight row: type, default, range, unit, doc.
  std::size_t row = text.find("  weight ");
  ASSERT_NE(row, std::string::npos) << text;
  const std::string line = text.substr(row, text.find('\n', row) - row);
  for (const char* cell : {"double", "0.5", "[0, 1]", "fraction", "unused"}) {
    EXPECT_TRUE(contains(line, cell)) << cell << " in: " << line;
  }
  EXPECT_TRUE(contains(text, "fast | exact")) << text;
  EXPECT_FALSE(contains(text, " \n")) << "trailing blanks:\n" << text;
}

TEST(PluginReport, inspect_says_when_a_stage_has_no_parameters) {
  PluginHost host(options_for({fixture_dir("shadow")}));
  const std::string text = format_plugin_inspect(*host.find_plugin_by_name("test-shadow"));
  EXPECT_TRUE(contains(text, "(no parameters)")) << text;
}
