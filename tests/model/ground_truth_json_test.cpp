#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cohandle/model/ground_truth.h"

using namespace cohandle;

TEST(GroundTruthJson, round_trips) {
  GroundTruth truth;
  truth.family = "cars";
  truth.seed = 18446744073709551615ULL;
  truth.surface_names = {"body:roof", "wheel-front-left:tread"};
  truth.couplings = {{"housing_radius", "wheel_radius", 1.15, 0.01, 0.005, "housing follows wheel"}};
  truth.models = {{"car-00", {{"wheel_radius", 0.33}, {"housing_radius", 0.3795}}, {0, 1, 1, 0}},
                  {"car-01", {{"wheel_radius", 0.1 + 0.2}}, {}}};
  const nlohmann::json j = truth;
  const GroundTruth back = nlohmann::json::parse(j.dump()).get<GroundTruth>();
  EXPECT_EQ(back.family, truth.family);
  EXPECT_EQ(back.seed, truth.seed);
  EXPECT_EQ(back.surface_names, truth.surface_names);
  ASSERT_EQ(back.couplings.size(), 1u);
  EXPECT_EQ(back.couplings[0].dependent, "housing_radius");
  EXPECT_EQ(back.couplings[0].source, "wheel_radius");
  EXPECT_EQ(back.couplings[0].factor, 1.15);
  EXPECT_EQ(back.couplings[0].offset, 0.01);
  EXPECT_EQ(back.couplings[0].noise_std, 0.005);
  EXPECT_EQ(back.couplings[0].doc, "housing follows wheel");
  ASSERT_EQ(back.models.size(), 2u);
  EXPECT_EQ(back.models[0].id, "car-00");
  EXPECT_EQ(back.models[0].parameters, truth.models[0].parameters);
  EXPECT_EQ(back.models[0].face_surface, truth.models[0].face_surface);
  // Doubles survive bit for bit.
  EXPECT_EQ(back.models[1].parameters.at("wheel_radius"), 0.1 + 0.2);
  EXPECT_TRUE(back.models[1].face_surface.empty());
}

TEST(GroundTruthJson, missing_required_key_throws) {
  nlohmann::json j = {{"dependent", "a"}, {"factor", 2.0}};
  EXPECT_THROW(j.get<Coupling>(), nlohmann::json::exception);
}
