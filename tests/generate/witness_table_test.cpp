// The families' witness tables against their own geometry: a DOF listed as witnessing a parameter
// must, over a sample of the family, follow that parameter more closely than any other.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cohandle/generate/generator.h"
#include "cohandle/learn/surface_truth.h"

using namespace cohandle;

namespace {

constexpr std::size_t kModels = 200;
// A surface must be in at least this many of them (the outer engines are in about one in six).
constexpr std::size_t kMinPresent = 20;
constexpr double kDensity = 0.5;

std::optional<double> correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 3) return std::nullopt;
  double mx = 0.0, my = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    mx += x[k];
    my += y[k];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    sxy += (x[k] - mx) * (y[k] - my);
    sxx += (x[k] - mx) * (x[k] - mx);
    syy += (y[k] - my) * (y[k] - my);
  }
  if (!(sxx > 1e-18 * std::max(1.0, mx * mx)) || !(syy > 1e-18 * std::max(1.0, my * my))) return std::nullopt;
  return sxy / std::sqrt(sxx * syy);
}

}  // namespace

TEST(WitnessTable, every_witness_dof_follows_its_own_parameter_most_closely) {
  for (const std::string& family : family_names()) {
    const FamilyInfo& info = family_info(family);
    GenerateOptions one;
    one.family = family;
    one.count = 1;
    const std::vector<std::string> names = generate_collection(one).truth->surface_names;
    std::map<std::string, int> id;
    for (std::size_t k = 0; k < names.size(); ++k) id[names[k]] = static_cast<int>(k);

    // Per model: its parameters and the DOFs of every surface it has.
    std::vector<std::map<std::string, double>> parameters;
    std::vector<std::map<int, std::map<Dof, double>>> dofs;
    for (std::size_t m = 0; m < kModels; ++m) {
      parameters.push_back(sample_parameters(family, 7, m));
      std::vector<int> face_surface;
      const Mesh mesh = build_model(family, parameters.back(), kDensity, &face_surface);
      std::map<int, std::map<Dof, double>> measured;
      for (const ParameterWitness& w : info.witnesses) {
        for (const std::string& s : w.surfaces) {
          const int surface = id.at(s);
          if (measured.count(surface) == 0) {
            auto values = truth_surface_dofs(mesh, face_surface, surface);
            if (!values.empty()) measured[surface] = std::move(values);
          }
        }
      }
      dofs.push_back(std::move(measured));
    }

    for (const ParameterWitness& w : info.witnesses) {
      for (const std::string& s : w.surfaces) {
        for (Dof dof : w.dofs) {
          const int surface = id.at(s);
          std::vector<std::size_t> present;
          std::vector<double> value;
          for (std::size_t m = 0; m < kModels; ++m) {
            auto it = dofs[m].find(surface);
            if (it == dofs[m].end() || it->second.count(dof) == 0) continue;
            present.push_back(m);
            value.push_back(it->second.at(dof));
          }
          const std::string what = family + " " + s + " " + to_string(dof) + " for " + w.parameter;
          ASSERT_GE(present.size(), kMinPresent) << what << ": the surface is in too few models";
          std::map<std::string, double> rho;
          for (const auto& [name, unused] : parameters.front()) {
            std::vector<double> p;
            for (std::size_t m : present) p.push_back(parameters[m].at(name));
            if (auto r = correlation(value, p)) rho[name] = std::abs(*r);
          }
          ASSERT_TRUE(rho.count(w.parameter)) << what << ": the DOF or the parameter does not vary";
          std::string closest = w.parameter;
          for (const auto& [name, r] : rho) {
            if (r > rho[closest]) closest = name;
          }
          std::ostringstream detail;
          detail.precision(3);
          detail << what << ": |rho| " << rho[w.parameter] << ", but " << rho[closest] << " with " << closest;
          EXPECT_EQ(closest, w.parameter) << detail.str();
        }
      }
    }
  }
}
