// The SDK header list in the source tree: what a plugin is written against, closed under
// #include, and without the host's internals.
#include <filesystem>

#include <gtest/gtest.h>

#include "sdk/sdk_test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;
using cohandle::test::cohandle_includes;
using cohandle::test::sdk_headers;

TEST(SdkHeaders, every_listed_header_exists) {
  for (const std::string& h : sdk_headers()) {
    if (h == "export.h") continue;  // generated into the build tree
    EXPECT_TRUE(fs::is_regular_file((fs::path(COHANDLE_SOURCE_DIR) / "framework" / "include") / "cohandle" / h)) << h;
  }
}

TEST(SdkHeaders, include_only_sdk_headers) {
  const std::set<std::string> sdk = sdk_headers();
  for (const std::string& h : sdk) {
    if (h == "export.h") continue;
    for (const std::string& inc : cohandle_includes(((fs::path(COHANDLE_SOURCE_DIR) / "framework" / "include") / "cohandle" / h).string())) {
      EXPECT_TRUE(sdk.count(inc)) << "SDK header cohandle/" << h << " includes cohandle/" << inc
                                  << ", which is not an SDK header (framework/CMakeLists.txt)";
    }
  }
}

TEST(SdkHeaders, hold_what_a_plugin_needs_and_none_of_the_host) {
  const std::set<std::string> sdk = sdk_headers();
  for (const char* needed : {"plugin/manifest.h", "stages/segmenter.h", "stages/abstractor.h", "stages/clusterer.h",
                             "params/param_schema.h", "model/mesh.h", "error.h", "version.h", "export.h"}) {
    EXPECT_TRUE(sdk.count(needed)) << needed;
  }
  for (const char* internal : {"plugin/plugin_host.h", "plugin/plugin_report.h", "pipeline/pipeline.h",
                               "pipeline/run_pipeline.h", "learn/learn_handles.h", "generate/generator.h",
                               "cluster/constrained_mean_shift.h"}) {
    EXPECT_FALSE(sdk.count(internal)) << internal;
  }
}

// docs/plugins.md names these as the reference plugins a third party can copy from.
TEST(SdkHeaders, the_reference_plugins_use_only_sdk_headers) {
  const std::set<std::string> sdk = sdk_headers();
  for (const char* plugin : {"plugins/segmenters/given_labels.cpp", "plugins/abstractors/primitive_fit.cpp",
                             "examples/plugin-template/src/kmeans.cpp",
                             "examples/plugin-template/src/kmeans_clusterer.cpp",
                             "examples/plugin-template/src/kmeans_clusterer.h",
                             "examples/plugin-template/src/plugin.cpp"}) {
    const std::set<std::string> includes = cohandle_includes(std::string(COHANDLE_SOURCE_DIR) + "/" + plugin);
    EXPECT_FALSE(includes.empty()) << plugin;
    for (const std::string& inc : includes) {
      EXPECT_TRUE(sdk.count(inc)) << plugin << " includes cohandle/" << inc << ", which is not installed";
    }
  }
}
