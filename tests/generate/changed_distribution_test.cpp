// Changed distributions of a family's independent parameters (docs/generator.md).
#include <cmath>

#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/generate/generator.h"

using namespace cohandle;

TEST(ChangedDistribution, draws_the_same_standard_normals_from_the_new_distribution) {
  const ParameterDistribution big = changed_distribution("cars", "wheel_radius", 0.40, 0.015);
  EXPECT_EQ(big.mean, 0.40);
  EXPECT_EQ(big.std, 0.015);
  EXPECT_LE(big.min, 0.40 - 3 * 0.015);
  EXPECT_GE(big.max, 0.40 + 3 * 0.015);  // the family's own bound (0.42) widens
  int unclamped = 0;
  for (std::size_t i = 0; i < 20; ++i) {
    const auto own = sample_parameters("cars", 7, i);
    const auto styled = sample_parameters("cars", 7, i, {{"wheel_radius", big}});
    // Model i keeps its z-score: the same random draw, in the new distribution.
    const double z = (own.at("wheel_radius") - 0.33) / 0.03;
    if (own.at("wheel_radius") > 0.26 && own.at("wheel_radius") < 0.42) {
      EXPECT_NEAR((styled.at("wheel_radius") - 0.40) / 0.015, z, 1e-9) << i;
      ++unclamped;
    }
    // The housing follows the wheel through its coupling, with the same noise draw.
    EXPECT_NEAR(styled.at("housing_radius") - 1.15 * styled.at("wheel_radius"),
                own.at("housing_radius") - 1.15 * own.at("wheel_radius"), 1e-12);
    for (const char* name : {"length", "width", "has_spoiler", "lower_height"}) {
      EXPECT_EQ(styled.at(name), own.at(name)) << name;
    }
  }
  EXPECT_GT(unclamped, 10);
  // No change: the same models.
  EXPECT_EQ(sample_parameters("cars", 7, 3, {}), sample_parameters("cars", 7, 3));
  // The collection records the values it was made with.
  GenerateOptions o;
  o.count = 3;
  o.seed = 7;
  o.distributions = {{"wheel_radius", big}};
  const Collection c = generate_collection(o);
  EXPECT_EQ(c.truth->models[2].parameters, sample_parameters("cars", 7, 2, o.distributions));
}

TEST(ChangedDistribution, keeps_the_std_unless_given_and_refuses_what_it_cannot_change) {
  EXPECT_EQ(changed_distribution("cars", "length", 5.0).std, 0.35);
  EXPECT_EQ(changed_distribution("cars", "has_spoiler", 0.9).mean, 0.9);
  // A coupled parameter follows its source: the message names it.
  try {
    changed_distribution("cars", "housing_radius", 0.5);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("follows 'wheel_radius'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(changed_distribution("cars", "wheel_diameter", 0.5), InputError);
  EXPECT_THROW(changed_distribution("cars", "has_spoiler", 1.5), InputError);  // a probability
  EXPECT_THROW(changed_distribution("cars", "length", -1.0), InputError);      // a length
  EXPECT_THROW(changed_distribution("cars", "length", NAN), InputError);
  EXPECT_THROW(changed_distribution("dragons", "length", 1.0), InputError);
  GenerateOptions o;
  o.distributions = {{"housing_radius", ParameterDistribution{0.4, 0.01, 0.3, 0.5}}};
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("housing_radius"), std::string::npos) << why;
}
