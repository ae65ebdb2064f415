// The built plugin, loaded the way the host loads it: its manifest carries the ABI of the headers
// it was compiled against, declares the kmeans cluster stage with a valid schema, and creates a
// working stage from the schema's defaults.
#include <dlfcn.h>

#include <memory>

#include <gtest/gtest.h>

#include <cohandle/params/resolve_params.h>
#include <cohandle/plugin/manifest.h>

namespace {

struct Library {
  void* handle = dlopen(KMEANS_PLUGIN_FILE, RTLD_NOW | RTLD_LOCAL);
  ~Library() {
    if (handle) dlclose(handle);
  }
  const cohandle_plugin_manifest* manifest() const {
    using Fn = const cohandle_plugin_manifest* (*)();
    auto fn = reinterpret_cast<Fn>(dlsym(handle, COHANDLE_PLUGIN_MANIFEST_SYMBOL));
    return fn ? fn() : nullptr;
  }
};

}  // namespace

TEST(Manifest, declares_the_kmeans_cluster_stage_at_the_sdk_abi) {
  Library lib;
  ASSERT_NE(lib.handle, nullptr) << dlerror();
  const cohandle_plugin_manifest* m = lib.manifest();
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->abi_major, static_cast<std::uint32_t>(COHANDLE_PLUGIN_ABI_MAJOR));
  EXPECT_EQ(m->abi_minor, static_cast<std::uint32_t>(COHANDLE_PLUGIN_ABI_MINOR));
  EXPECT_STREQ(m->name, "kmeans");
  EXPECT_EQ(m->error, nullptr) << m->error;
  ASSERT_EQ(m->stage_count, 1u);
  EXPECT_STREQ(m->stages[0].kind, "cluster");
  EXPECT_STREQ(m->stages[0].name, "kmeans");
  const auto schema = nlohmann::json::parse(m->stages[0].schema_json).get<cohandle::ParamSchema>();
  std::string why;
  EXPECT_TRUE(schema.is_valid(&why)) << why;
  ASSERT_NE(schema.find("clusters"), nullptr);
  EXPECT_EQ(schema.find("clusters")->type, cohandle::ParamType::Int);
}

TEST(Manifest, creates_a_clusterer_from_the_defaults_and_reports_bad_parameters) {
  Library lib;
  ASSERT_NE(lib.handle, nullptr) << dlerror();
  const cohandle_plugin_manifest* m = lib.manifest();
  ASSERT_NE(m, nullptr);
  const auto schema = nlohmann::json::parse(m->stages[0].schema_json).get<cohandle::ParamSchema>();
  std::vector<cohandle::ParamIssue> issues;
  const nlohmann::json params = cohandle::resolve_params(schema, nlohmann::json::object(), &issues);
  ASSERT_TRUE(issues.empty());

  char error[256] = "";
  void* made = m->create_stage(0, params.dump().c_str(), error, sizeof error);
  ASSERT_NE(made, nullptr) << error;
  auto* stage = static_cast<cohandle::Stage*>(made);
  EXPECT_EQ(stage->kind(), cohandle::StageKind::Cluster);
  EXPECT_NE(dynamic_cast<cohandle::Clusterer*>(stage), nullptr);
  m->destroy_stage(made);

  // Parameters missing a key: the constructor's exception stays inside the plugin and comes
  // back as text.
  EXPECT_EQ(m->create_stage(0, "{}", error, sizeof error), nullptr);
  EXPECT_NE(std::string(error).find("clusters"), std::string::npos) << error;
}
