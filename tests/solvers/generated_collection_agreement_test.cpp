// sqp, ceres and lp on the propagation problems of a generated collection: the same edits (two
// Eq. 4 edits and an Eq. 6 style transfer), the same learned model. Issue 4 asks that sqp and
// ceres reach objective values within 1e-6 relative of each other on such problems; all three end
// on a certified optimum of the same LP, so all three must agree, on every task.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

using namespace cohandle::test;

namespace {

std::string pipeline(const std::string& solver) {
  return "version: 1\n"
         "name: agreement\n"
         "seed: 2\n"
         "collection: { generate: cars, count: 8, seed: 5 }\n"
         "stages:\n"
         "  segment: { plugin: given-labels }\n"
         "  abstract: { plugin: primitive-fit }\n"
         "  cluster: { plugin: constrained-mean-shift }\n"
         "  propagate: { plugin: " + solver + " }\n"
         "  propagation: { constraints: ranges }\n"
         "tasks:\n"
         "  - edit: { shape: car-02, handle: \"wheel-front-left:radial\", set: { r: \"+15%\" } }\n"
         "  - edit: { shape: car-04, handle: \"wheel-back-right:radial\", set: { r: \"-10%\" } }\n"
         "  - alter: { shape: car-06 }\n"
         "output: { segments: false }\n";
}

// Runs the pipeline with each solver into out-<solver>/ under `dir`.
void run_with(const TempDir& dir, const std::vector<std::string>& solvers) {
  for (const std::string& solver : solvers) {
    write_file(dir / (solver + ".yaml"), pipeline(solver));
    const CommandResult r = run_cohandle("run " + solver + ".yaml --quiet --out out-" + solver, dir.path().string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
}

nlohmann::json plan(const std::filesystem::path& run, const std::string& folder) {
  return nlohmann::json::parse(read_file((run / "edits" / folder / "edit_plan.json").string()));
}

}  // namespace

// "<k> blocks, <k> certified optimal": every block of the task carries an optimality certificate.
bool every_block_certified(const std::string& message) {
  const std::size_t comma = message.find(", ");
  if (comma == std::string::npos) return false;
  const int blocks = std::atoi(message.c_str() + comma + 2);
  const std::string claim = std::to_string(blocks) + (blocks == 1 ? " block, " : " blocks, ") + std::to_string(blocks) +
                            " certified optimal";
  return blocks > 0 && message.find(claim) != std::string::npos;
}

TEST(SolverAgreement, sqp_ceres_and_lp_reach_one_certified_optimum_on_a_generated_collection) {
  const std::vector<std::string> solvers = {"sqp", "ceres", "lp"};
  TempDir dir;
  run_with(dir, solvers);
  if (HasFatalFailure()) return;
  double worst = 0.0;
  for (const std::string folder : {"0-car-02", "1-car-04", "2-car-06"}) {
    std::vector<double> objective;
    for (const std::string& solver : solvers) {
      const nlohmann::json p = plan(dir.path() / ("out-" + solver), folder);
      SCOPED_TRACE(folder + " " + solver + ": " + p.at("message").get<std::string>());
      // Each result carries status, objective before and after, iterations and seconds.
      EXPECT_EQ(p.at("status"), "converged");
      EXPECT_TRUE(every_block_certified(p.at("message").get<std::string>()));
      EXPECT_GE(p.at("iterations").get<int>(), 1);
      EXPECT_GT(p.at("seconds").get<double>(), 0.0);
      const double before = p.at("objective_before").get<double>(), after = p.at("objective").get<double>();
      EXPECT_DOUBLE_EQ(before, plan(dir.path() / "out-lp", folder).at("objective_before").get<double>());  // one problem
      EXPECT_LT(after, before);
      objective.push_back(after);
    }
    for (std::size_t a = 0; a < solvers.size(); ++a) {
      for (std::size_t b = a + 1; b < solvers.size(); ++b) {
        const double relative =
            std::abs(objective[a] - objective[b]) / std::max(std::abs(objective[a]), std::abs(objective[b]));
        EXPECT_LE(relative, 1e-6) << folder << ": " << solvers[a] << " " << objective[a] << ", " << solvers[b] << " "
                                  << objective[b];
        worst = std::max(worst, relative);
      }
    }
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.3e", worst);
  RecordProperty("worst_relative_difference", text);
}
