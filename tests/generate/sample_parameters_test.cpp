#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "cohandle/error.h"
#include "cohandle/generate/generator.h"

using namespace cohandle;

namespace {

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i] / n;
    mb += b[i] / n;
  }
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

std::vector<std::map<std::string, double>> samples(const std::string& family, int n) {
  std::vector<std::map<std::string, double>> out;
  for (int i = 0; i < n; ++i) out.push_back(sample_parameters(family, 42, static_cast<std::size_t>(i)));
  return out;
}

std::vector<double> column(const std::vector<std::map<std::string, double>>& s, const std::string& name) {
  std::vector<double> values;
  for (const auto& p : s) values.push_back(p.at(name));
  return values;
}

}  // namespace

TEST(SampleParameters, documented_couplings_show_in_the_samples) {
  const auto cars = samples("cars", 200);
  EXPECT_GT(correlation(column(cars, "housing_radius"), column(cars, "wheel_radius")), 0.8);
  EXPECT_GT(correlation(column(cars, "width"), column(cars, "length")), 0.8);
  const auto planes = samples("airplanes", 200);
  EXPECT_GT(correlation(column(planes, "wing_span"), column(planes, "fuselage_length")), 0.8);
}

TEST(SampleParameters, dependents_scatter_around_their_conditional_mean) {
  for (const std::string& family : family_names()) {
    const auto s = samples(family, 200);
    for (const Coupling& c : family_info(family).couplings) {
      double mean = 0.0, square = 0.0;
      for (const auto& p : s) {
        const double residual = p.at(c.dependent) - (c.factor * p.at(c.source) + c.offset);
        mean += residual / s.size();
        square += residual * residual / s.size();
      }
      const double stddev = std::sqrt(square - mean * mean);
      EXPECT_LT(std::abs(mean), 0.3 * c.noise_std) << family << " " << c.dependent;
      EXPECT_NEAR(stddev, c.noise_std, 0.25 * c.noise_std) << family << " " << c.dependent;
    }
  }
}

TEST(SampleParameters, samples_stay_in_range_and_flags_are_binary) {
  for (const std::string& family : family_names()) {
    const FamilyInfo& info = family_info(family);
    for (const auto& p : samples(family, 50)) {
      ASSERT_EQ(p.size(), info.parameters.size());
      for (const FamilyParameter& spec : info.parameters) {
        const double v = p.at(spec.name);
        EXPECT_GE(v, spec.min) << spec.name;
        EXPECT_LE(v, spec.max) << spec.name;
        if (spec.unit == "flag") {
          EXPECT_TRUE(v == 0.0 || v == 1.0) << spec.name;
        }
        if (spec.unit == "count") {
          EXPECT_EQ(v, std::round(v)) << spec.name;
        }
      }
    }
  }
}

TEST(SampleParameters, depends_only_on_seed_and_index) {
  EXPECT_EQ(sample_parameters("cars", 9, 4), sample_parameters("cars", 9, 4));
  EXPECT_NE(sample_parameters("cars", 9, 4), sample_parameters("cars", 9, 5));
  EXPECT_NE(sample_parameters("cars", 9, 4), sample_parameters("cars", 10, 4));
}

TEST(FamilyInfo, tables_are_documented_and_consistent) {
  EXPECT_EQ(family_names(), (std::vector<std::string>{"airplanes", "bicycles", "cars", "scooters"}));
  for (const std::string& family : family_names()) {
    const FamilyInfo& info = family_info(family);
    EXPECT_EQ(info.name, family);
    EXPECT_FALSE(info.description.empty());
    for (const FamilyParameter& p : info.parameters) {
      EXPECT_FALSE(p.doc.empty()) << p.name;
      EXPECT_FALSE(p.unit.empty()) << p.name;
      EXPECT_LE(p.min, p.max) << p.name;
      EXPECT_GT(p.std, 0.0) << p.name;
    }
    EXPECT_FALSE(info.couplings.empty()) << family;
    for (const Coupling& c : info.couplings) EXPECT_FALSE(c.doc.empty()) << c.dependent;
  }
  try {
    family_info("boats");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (const std::string& family : family_names()) EXPECT_NE(message.find(family), std::string::npos) << message;
  }
}
