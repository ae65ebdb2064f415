#include <gtest/gtest.h>

#include "cohandle/plugin/plugin_host.h"
#include "cohandle/version.h"

using namespace cohandle;

TEST(AbiCompatible, accepts_the_host_version) {
  std::string why = "untouched";
  EXPECT_TRUE(abi_compatible(COHANDLE_PLUGIN_ABI_MAJOR, COHANDLE_PLUGIN_ABI_MINOR, &why));
  EXPECT_EQ(why, "untouched");
}

TEST(AbiCompatible, accepts_every_older_minor) {
  for (int minor = 0; minor <= COHANDLE_PLUGIN_ABI_MINOR; ++minor) {
    EXPECT_TRUE(abi_compatible(COHANDLE_PLUGIN_ABI_MAJOR, minor, nullptr)) << minor;
  }
}

TEST(AbiCompatible, rejects_a_newer_minor_naming_both_versions) {
  std::string why;
  EXPECT_FALSE(abi_compatible(COHANDLE_PLUGIN_ABI_MAJOR, COHANDLE_PLUGIN_ABI_MINOR + 1, &why));
  const std::string host = std::to_string(COHANDLE_PLUGIN_ABI_MAJOR) + "." + std::to_string(COHANDLE_PLUGIN_ABI_MINOR);
  const std::string plugin =
      std::to_string(COHANDLE_PLUGIN_ABI_MAJOR) + "." + std::to_string(COHANDLE_PLUGIN_ABI_MINOR + 1);
  EXPECT_NE(why.find("ABI " + plugin), std::string::npos) << why;
  EXPECT_NE(why.find(host), std::string::npos) << why;
  EXPECT_NE(why.find("rebuild the plugin"), std::string::npos) << why;
}

TEST(AbiCompatible, rejects_an_older_or_newer_major) {
  std::string why;
  EXPECT_FALSE(abi_compatible(COHANDLE_PLUGIN_ABI_MAJOR + 1, 0, &why));
  EXPECT_NE(why.find("major"), std::string::npos) << why;
  EXPECT_FALSE(abi_compatible(COHANDLE_PLUGIN_ABI_MAJOR - 1, COHANDLE_PLUGIN_ABI_MINOR, nullptr));
  EXPECT_FALSE(abi_compatible(-1, 0, nullptr));
}
