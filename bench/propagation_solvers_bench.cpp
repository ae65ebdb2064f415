// Constraint propagation (issue target: under 1 ms median for a model of up to 50 handles): every
// installed propagator (sqp, ceres, he-sun, ...) with its defaults on the same seeded random
// problems of 50 handles (2 to 6 DOFs each, about 150-300 variables; the first handle edited, the
// second anchored; about 1.5 conditionals per variable and a marginal on half of them;
// tests/solvers/random_propagation_problem.h). Times are the solve() call alone (wall clock),
// medians over the problems; also the median relative gap of each solver's YK14 objective above
// the best one found on the problem.
//
// Usage: propagation_solvers_bench [--problems N] [--handles H] [--unpolished]
//   --problems N  random problems per solver (default 21)
//   --handles H   handles per problem (default 50)
//   --unpolished  also run every solver with polish: false (its method alone, no vertex snap or
//                 active-set finish), listed as <solver>-unpolished
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/propagator.h"
#include "solvers/random_propagation_problem.h"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

int usage(const char* why) {
  std::fprintf(stderr, "propagation_solvers_bench: %s\nusage: propagation_solvers_bench [--problems N] [--handles H] [--unpolished]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int problems = 21, handles = 50;
  bool unpolished = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--unpolished") {
      unpolished = true;
    } else if ((a == "--problems" || a == "--handles") && i + 1 < argc) {
      const int v = std::atoi(argv[++i]);
      if (v < 1) return usage("the value must be a positive integer");
      (a == "--problems" ? problems : handles) = v;
    } else {
      return usage(("unknown argument " + a).c_str());
    }
  }

  cohandle::PluginHost::Options host_options;
  host_options.search_path = cohandle::plugin_search_path({});
  cohandle::PluginHost host(host_options);
  const std::vector<std::string> names = host.stage_names(cohandle::StageKind::Propagate);
  if (names.empty()) return usage("no propagator plugins on the search path");

  std::vector<cohandle::PropagationProblem> set;
  std::vector<double> variables, terms;
  for (int k = 0; k < problems; ++k) {
    cohandle::test::RandomProblemOptions o;
    o.handles = handles;
    set.push_back(cohandle::test::random_propagation_problem(1000 + static_cast<std::uint64_t>(k), o));
    variables.push_back(static_cast<double>(set.back().variables.size()));
    terms.push_back(static_cast<double>(set.back().terms.size()));
  }

  struct Result {
    std::vector<double> ms, objective, iterations;
    int converged = 0;
  };
  std::map<std::string, Result> results;
  std::vector<std::pair<std::string, bool>> runs;  // (solver, polished)
  for (const std::string& name : names) {
    runs.emplace_back(name, true);
    if (unpolished) runs.emplace_back(name, false);
  }
  for (const auto& [name, polished] : runs) {
    nlohmann::json params = nlohmann::json::object();
    if (!polished) params["polish"] = false;
    auto stage = std::dynamic_pointer_cast<cohandle::Propagator>(host.create(cohandle::StageKind::Propagate, name, params));
    Result& r = results[polished ? name : name + "-unpolished"];
    for (const cohandle::PropagationProblem& p : set) {
      const auto t0 = Clock::now();
      const cohandle::PropagationSolution s = stage->solve(p, cohandle::StageContext());
      r.ms.push_back(1e3 * std::chrono::duration<double>(Clock::now() - t0).count());
      r.objective.push_back(s.objective_after);
      r.iterations.push_back(static_cast<double>(s.iterations));
      r.converged += s.status == "converged";
    }
  }
  std::vector<double> best(set.size(), 1e300);
  for (const auto& [name, r] : results) {
    for (std::size_t k = 0; k < set.size(); ++k) best[k] = std::min(best[k], r.objective[k]);
  }

  std::printf("%d problems of %d handles: median %.0f variables, %.0f terms\n\n", problems, handles, median(variables),
              median(terms));
  std::printf("%-18s %10s %10s %10s %12s %10s %16s\n", "solver", "ms_median", "ms_min", "ms_max", "iterations",
              "converged", "gap_to_best_med");
  for (const auto& [name, r] : results) {
    std::vector<double> gap;
    for (std::size_t k = 0; k < set.size(); ++k) gap.push_back((r.objective[k] - best[k]) / std::max(best[k], 1e-300));
    std::printf("%-18s %10.3f %10.3f %10.3f %12.0f %7d/%-3zu %16.2e\n", name.c_str(), median(r.ms),
                *std::min_element(r.ms.begin(), r.ms.end()), *std::max_element(r.ms.begin(), r.ms.end()),
                median(r.iterations), r.converged, set.size(), median(gap));
  }
  std::printf("\n");
  for (const auto& [name, r] : results) {
    std::printf("propagate.%s.ms_median=%.4f\n", name.c_str(), median(r.ms));
  }
  std::printf("propagate.variables_median=%.0f\n", median(variables));
  return 0;
}
