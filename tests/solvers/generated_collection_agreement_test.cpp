// sqp and ceres on the propagation problems of a generated collection: the same edits, the same
// learned model; where both converge, objective values within 1e-6 relative (issue 4's
// requirement), and neither claims convergence at a point worse than the other's.
#include <cmath>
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

TEST(SolverAgreement, sqp_and_ceres_reach_the_same_objective_on_a_generated_collection) {
  TempDir dir;
  run_with(dir, {"sqp", "ceres"});
  if (HasFatalFailure()) return;
  int both_converged = 0;
  for (const std::string folder : {"0-car-02", "1-car-04", "2-car-06"}) {
    const nlohmann::json a = plan(dir.path() / "out-sqp", folder);
    const nlohmann::json b = plan(dir.path() / "out-ceres", folder);
    const double before = a.at("objective_before").get<double>();
    EXPECT_DOUBLE_EQ(before, b.at("objective_before").get<double>()) << folder;  // one problem
    const double fa = a.at("objective").get<double>(), fb = b.at("objective").get<double>();
    EXPECT_LE(fa, before + 1e-12) << folder;
    EXPECT_LE(fb, before + 1e-12) << folder;
    // "converged" means every block is certified optimal (or its method converged without the
    // finish); two converged answers to one LP have one objective.
    if (a.at("status") == "converged" && b.at("status") == "converged") {
      ++both_converged;
      EXPECT_NEAR(fa, fb, 1e-6 * std::max(1.0, std::abs(fa))) << folder << ": sqp " << fa << ", ceres " << fb;
    }
    // A status other than converged must come with the lower objective not being proven optimal:
    // whichever is lower, the other solver did not claim convergence at a worse point.
    if (fa > fb + 1e-6 * std::max(1.0, std::abs(fb))) {
      EXPECT_NE(a.at("status"), "converged") << folder << ": sqp claims convergence at " << fa << " > " << fb;
    }
    if (fb > fa + 1e-6 * std::max(1.0, std::abs(fa))) {
      EXPECT_NE(b.at("status"), "converged") << folder << ": ceres claims convergence at " << fb << " > " << fa;
    }
  }
  EXPECT_GE(both_converged, 1);
}

// lp solves the same LP exactly (simplex, then the certificate of the shared finish): it converges on
// every task, and no other solver ends below it by more than the certificate's tolerance.
TEST(SolverAgreement, lp_certifies_every_task_and_bounds_the_others) {
  TempDir dir;
  run_with(dir, {"lp", "sqp", "ceres"});
  if (HasFatalFailure()) return;
  for (const std::string folder : {"0-car-02", "1-car-04", "2-car-06"}) {
    const nlohmann::json lp = plan(dir.path() / "out-lp", folder);
    EXPECT_EQ(lp.at("status"), "converged") << folder << ": " << lp.at("message");
    const double best = lp.at("objective").get<double>();
    for (const std::string other : {"sqp", "ceres"}) {
      const double f = plan(dir.path() / ("out-" + other), folder).at("objective").get<double>();
      EXPECT_GE(f, best - 1e-4 * std::max(1.0, best)) << folder << ": " << other << " " << f << " below lp " << best;
    }
  }
}
