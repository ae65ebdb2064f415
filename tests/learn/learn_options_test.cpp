#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cohandle/learn/learn_handles.h"

using namespace cohandle;

TEST(LearnOptions, defaults_are_valid_and_match_the_paper) {
  const LearnOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why)) << why;
  EXPECT_EQ(o.translation_std, 0.05);
  EXPECT_EQ(o.rotation_std_deg, 10.0);
  EXPECT_EQ(o.scale_std, 0.05);
  EXPECT_EQ(o.family_threshold, 0.9);
  EXPECT_EQ(o.range_sigmas, 3.0);
}

TEST(LearnOptions, invalid_values_name_the_option) {
  const auto why_for = [](auto change) {
    LearnOptions o;
    change(o);
    std::string why;
    EXPECT_FALSE(o.is_valid(&why));
    return why;
  };
  EXPECT_NE(why_for([](LearnOptions& o) { o.translation_std = 0; }).find("translation_std"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.rotation_std_deg = std::nan(""); }).find("rotation_std_deg"),
            std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.family_threshold = 1.2; }).find("(0, 1]"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.planarity = "flat"; }).find("planarity"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.dof_mode = "x"; }).find("dof_mode"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.min_shared_models = 3; }).find("min_shared_models"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.min_correlation = -0.1; }).find("min_correlation"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.max_conditionals_per_dof = 0; }).find("max_conditionals_per_dof"),
            std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.contact_distance = -1; }).find("contact_distance"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.cubic_gain = 0; }).find("cubic_gain"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.range_sigmas = -3; }).find("range_sigmas"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.scale_std = 0; }).find("scale_std"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.significance = 0; }).find("significance"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.slab_ratio = -1; }).find("slab_ratio"), std::string::npos);
  EXPECT_NE(why_for([](LearnOptions& o) { o.size_identity_agreement = 2; }).find("size_identity_agreement"), std::string::npos);
}

TEST(LearnOptions, schema_mirrors_the_options) {
  const ParamSchema schema = learn_options_schema();
  std::string why;
  EXPECT_TRUE(schema.is_valid(&why)) << why;
  EXPECT_EQ(schema.params.size(), 29u);
  ASSERT_NE(schema.find("rotation_std_deg"), nullptr);
  EXPECT_EQ(schema.find("rotation_std_deg")->unit, "deg");
  ASSERT_NE(schema.find("dof_mode"), nullptr);
  EXPECT_EQ(schema.find("dof_mode")->choices.size(), 3u);
  // Defaults in the schema read back as the struct's defaults.
  nlohmann::json params = nlohmann::json::object();
  for (const ParamSpec& p : schema.params) params[p.name] = p.default_value;
  const LearnOptions from_schema = learn_options_from_json(params);
  const LearnOptions defaults;
  EXPECT_EQ(from_schema.translation_std, defaults.translation_std);
  EXPECT_EQ(from_schema.planarity, defaults.planarity);
  EXPECT_EQ(from_schema.min_shared_models, defaults.min_shared_models);
  EXPECT_EQ(from_schema.cubic_gain, defaults.cubic_gain);
  EXPECT_TRUE(from_schema.mirror_identities);
  EXPECT_TRUE(from_schema.orientation_identities);
  EXPECT_TRUE(from_schema.primitive_identities);
  EXPECT_TRUE(from_schema.skip_normal_spans);
  EXPECT_TRUE(from_schema.skip_normal_centres);
  EXPECT_TRUE(from_schema.cross_axis_placements_last);
  EXPECT_TRUE(from_schema.placements_last);
  EXPECT_EQ(from_schema.slab_ratio, defaults.slab_ratio);
  EXPECT_TRUE(from_schema.skip_turned_spans);
  EXPECT_EQ(from_schema.size_identity_agreement, defaults.size_identity_agreement);
}

TEST(LearnOptions, parameters_are_read_by_field_name) {
  const LearnOptions o = learn_options_from_json(
      {{"translation_std", 0.1}, {"dof_mode", "ranged"}, {"max_conditionals_per_dof", 3}, {"planarity", "printed"}});
  EXPECT_EQ(o.translation_std, 0.1);
  EXPECT_EQ(o.dof_mode, "ranged");
  EXPECT_EQ(o.max_conditionals_per_dof, 3);
  EXPECT_EQ(o.planarity, "printed");
  EXPECT_EQ(o.rotation_std_deg, 10.0);
  const LearnOptions off = learn_options_from_json(
      {{"mirror_identities", false}, {"orientation_identities", false}, {"primitive_identities", false}});
  EXPECT_FALSE(off.mirror_identities);
  EXPECT_FALSE(off.orientation_identities);
  EXPECT_FALSE(off.primitive_identities);
  const LearnOptions plain =
      learn_options_from_json({{"skip_normal_spans", false}, {"skip_normal_centres", false}, {"cross_axis_placements_last", false}});
  EXPECT_FALSE(plain.skip_normal_spans);
  EXPECT_FALSE(plain.skip_normal_centres);
  EXPECT_FALSE(plain.cross_axis_placements_last);
  const LearnOptions sizes = learn_options_from_json({{"placements_last", false}, {"size_identity_agreement", 1.0}});
  EXPECT_FALSE(sizes.placements_last);
  EXPECT_EQ(sizes.size_identity_agreement, 1.0);
  EXPECT_TRUE(plain.primitive_identities);
}
