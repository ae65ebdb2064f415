#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/generate/generator.h"

using namespace cohandle;

TEST(RebuildParameters, coupled_parameters_follow_their_conditional_mean) {
  const auto original = sample_parameters("cars", 3, 2);
  const auto rebuilt = rebuild_parameters("cars", original, {{"wheel_radius", 0.4}});
  EXPECT_EQ(rebuilt.at("wheel_radius"), 0.4);
  EXPECT_DOUBLE_EQ(rebuilt.at("housing_radius"), 1.15 * 0.4);
  // Parameters not coupled to the change keep their values.
  for (const char* name : {"length", "width", "wheel_width", "housing_width", "has_spoiler"}) {
    EXPECT_EQ(rebuilt.at(name), original.at(name)) << name;
  }
}

TEST(RebuildParameters, follows_chains_of_couplings) {
  const auto original = sample_parameters("cars", 3, 2);
  const auto rebuilt = rebuild_parameters("cars", original, {{"length", 5.0}});
  EXPECT_DOUBLE_EQ(rebuilt.at("width"), 0.25 * 5.0 + 0.7);
  EXPECT_DOUBLE_EQ(rebuilt.at("wheelbase"), 0.6 * 5.0);
  EXPECT_DOUBLE_EQ(rebuilt.at("cabin_length"), 0.55 * 5.0);
  EXPECT_DOUBLE_EQ(rebuilt.at("roof_box_length"), 0.6 * 0.55 * 5.0);
  EXPECT_EQ(rebuilt.at("wheel_radius"), original.at("wheel_radius"));
}

TEST(RebuildParameters, changed_dependents_are_kept) {
  const auto original = sample_parameters("cars", 3, 2);
  const auto rebuilt = rebuild_parameters("cars", original, {{"length", 5.0}, {"cabin_length", 2.0}});
  EXPECT_EQ(rebuilt.at("cabin_length"), 2.0);
  EXPECT_DOUBLE_EQ(rebuilt.at("roof_box_length"), 0.6 * 2.0);
}

TEST(RebuildParameters, no_change_is_the_identity) {
  const auto original = sample_parameters("bicycles", 8, 1);
  EXPECT_EQ(rebuild_parameters("bicycles", original, {}), original);
}

TEST(RebuildParameters, unknown_or_missing_names_throw) {
  const auto original = sample_parameters("cars", 3, 2);
  EXPECT_THROW(rebuild_parameters("cars", original, {{"wingspan", 1.0}}), InputError);
  auto partial = original;
  partial.erase("length");
  EXPECT_THROW(rebuild_parameters("cars", partial, {{"wheel_radius", 0.3}}), InputError);
}
