#include <gtest/gtest.h>

#include "cohandle/params/resolve_params.h"

using namespace cohandle;

namespace {

ParamSchema sample_schema() {
  ParamSchema s;
  s.add_double("coverage", 0.9, "fraction of samples covered", 0.0, 1.0);
  s.add_int("iterations", 50, "maximum iterations", 1, 1000);
  s.add_bool("refit", true, "refit after clustering");
  s.add_enum("method", "box", {"box", "cylinder", "sphere"}, "primitive");
  s.add_list("weights", ParamType::Double, {1.0, 2.0}, "per-feature weights");
  s.add_vec3("up", {0, 1, 0}, "up axis");
  s.add_string("tag", "x", "free text");
  return s;
}

std::string issues_text(const std::vector<ParamIssue>& issues) {
  std::string text;
  for (const auto& i : issues) text += i.key + ": " + i.message + "\n";
  return text;
}

}  // namespace

TEST(ResolveParams, fills_every_default) {
  std::vector<ParamIssue> issues;
  nlohmann::json r = resolve_params(sample_schema(), nullptr, &issues);
  EXPECT_TRUE(issues.empty());
  EXPECT_EQ(r["coverage"], 0.9);
  EXPECT_EQ(r["iterations"], 50);
  EXPECT_EQ(r["method"], "box");
  EXPECT_EQ(r["up"], nlohmann::json({0, 1, 0}));
}

TEST(ResolveParams, keeps_given_values_and_promotes_ints_to_doubles) {
  std::vector<ParamIssue> issues;
  nlohmann::json r = resolve_params(sample_schema(), {{"coverage", 1}, {"weights", {3, 4.5}}}, &issues);
  EXPECT_TRUE(issues.empty()) << issues_text(issues);
  EXPECT_TRUE(r["coverage"].is_number_float());
  EXPECT_EQ(r["coverage"], 1.0);
  EXPECT_EQ(r["weights"], nlohmann::json({3.0, 4.5}));
}

TEST(ResolveParams, unknown_key_suggests_the_closest) {
  std::vector<ParamIssue> issues;
  resolve_params(sample_schema(), {{"coverag", 0.5}}, &issues);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "coverag");
  EXPECT_NE(issues[0].message.find("did you mean 'coverage'"), std::string::npos) << issues[0].message;
}

TEST(ResolveParams, out_of_range_names_value_and_bound) {
  std::vector<ParamIssue> issues;
  resolve_params(sample_schema(), {{"coverage", 1.5}, {"iterations", 0}}, &issues);
  ASSERT_EQ(issues.size(), 2u) << issues_text(issues);
  std::string text = issues_text(issues);
  EXPECT_NE(text.find("coverage: value 1.5 is out of range [0, 1]"), std::string::npos) << text;
  EXPECT_NE(text.find("iterations: value 0 is out of range [1, 1000]"), std::string::npos) << text;
}

TEST(ResolveParams, wrong_types_are_reported) {
  std::vector<ParamIssue> issues;
  resolve_params(sample_schema(),
                 {{"iterations", 2.5}, {"refit", "yes"}, {"up", {1, 2}}, {"weights", {1, "a"}}, {"method", "cube"}},
                 &issues);
  std::string text = issues_text(issues);
  EXPECT_EQ(issues.size(), 5u) << text;
  EXPECT_NE(text.find("iterations: expected an integer, got 2.5"), std::string::npos) << text;
  EXPECT_NE(text.find("refit: expected true or false"), std::string::npos) << text;
  EXPECT_NE(text.find("up: expected 3 numbers"), std::string::npos) << text;
  EXPECT_NE(text.find("weights[1]: expected a number"), std::string::npos) << text;
  EXPECT_NE(text.find("method: 'cube' is not one of: box, cylinder, sphere"), std::string::npos) << text;
}

TEST(ResolveParams, non_mapping_params_are_reported) {
  std::vector<ParamIssue> issues;
  resolve_params(sample_schema(), nlohmann::json::array({1, 2}), &issues);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_TRUE(issues[0].key.empty());
}

TEST(ParamSchema, rejects_bad_declarations) {
  std::string why;
  ParamSchema twice;
  twice.add_int("n", 1, "");
  twice.add_int("n", 2, "");
  EXPECT_FALSE(twice.is_valid(&why));
  EXPECT_NE(why.find("declared twice"), std::string::npos);
  ParamSchema out_of_range;
  out_of_range.add_double("x", 2.0, "", 0.0, 1.0);
  EXPECT_FALSE(out_of_range.is_valid(&why));
  ParamSchema bad_enum;
  bad_enum.add_enum("e", "d", {"a", "b"}, "");
  EXPECT_FALSE(bad_enum.is_valid(&why));
  EXPECT_TRUE(sample_schema().is_valid(&why)) << why;
}

TEST(ParamSchema, json_round_trip_keeps_everything) {
  ParamSchema s = sample_schema();
  nlohmann::json j = s;
  ParamSchema copy = j.get<ParamSchema>();
  EXPECT_EQ(nlohmann::json(copy), j);
  EXPECT_EQ(copy.find("method")->choices.size(), 3u);
  EXPECT_EQ(*copy.find("coverage")->max, 1.0);
}

TEST(DidYouMean, finds_close_words_only) {
  EXPECT_EQ(closest_match("given-label", {"given-labels", "components-creases"}), "given-labels");
  EXPECT_EQ(closest_match("zzz", {"given-labels"}), "");
}
