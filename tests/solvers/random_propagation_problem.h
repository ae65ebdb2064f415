#pragma once
// Seeded random propagation problems shaped like the ones built from a learned handle model:
// handles with 2..6 DOFs, the first handle edited by the user and the second anchored (both
// fixed), Eq. 3 conditionals x_dep - slope x_src - (mu_dep - slope mu_src) with slopes near +-1,
// marginals x - mu, sigmas log-uniform in [1e-3, 1], YK14 weights 1/sigma, and some free DOFs
// bounded tightly around their current value. Used by tests/solvers and the solver benchmark.
#include <cmath>
#include <cstdint>
#include <random>

#include "cohandle/stages/propagator.h"

namespace cohandle::test {

struct RandomProblemOptions {
  int handles = 10;
  double conditionals_per_variable = 1.5;  ///< conditional terms per variable, on average
  double marginal_fraction = 0.5;          ///< share of variables with a marginal term
  double bounded_fraction = 0.2;           ///< share of free variables with bounds
};

inline PropagationProblem random_propagation_problem(std::uint64_t seed, const RandomProblemOptions& o = {}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * unit(rng); };
  auto sigma = [&] { return std::pow(10.0, uniform(-3.0, 0.0)); };

  PropagationProblem p;
  std::vector<double> mean;  // the "collection mean" of each DOF
  for (int h = 0; h < o.handles; ++h) {
    const int dofs = 2 + static_cast<int>(unit(rng) * 5.0);
    const HandleRole role = h == 0 ? HandleRole::UserEdited : h == 1 ? HandleRole::Anchored : HandleRole::SystemSet;
    for (int d = 0; d < dofs; ++d) {
      PropagationVariable v;
      v.handle = h;
      v.dof = static_cast<Dof>(d < 3 ? d : 3 + d);  // Tx, Ty, Tz, then Sx, Sy, Sz
      v.role = role;
      v.current = d < 3 ? uniform(-0.5, 0.5) : uniform(0.1, 1.0);
      mean.push_back(v.current + uniform(-0.1, 0.1));
      if (role != HandleRole::SystemSet) {
        v.fixed = true;
        v.fixed_value = role == HandleRole::UserEdited ? v.current + uniform(-0.3, 0.3) : v.current;
      } else if (unit(rng) < o.bounded_fraction) {
        v.lower = v.current - uniform(0.0, 0.05);
        v.upper = v.current + uniform(0.0, 0.05);
      }
      p.variables.push_back(v);
    }
  }
  const int n = static_cast<int>(p.variables.size());
  const int conditionals = static_cast<int>(std::lround(o.conditionals_per_variable * n));
  for (int c = 0; c < conditionals; ++c) {
    const int dep = static_cast<int>(unit(rng) * n) % n;
    int src = static_cast<int>(unit(rng) * (n - 1)) % (n - 1);
    if (src >= dep) ++src;
    const double slope = (unit(rng) < 0.5 ? -1.0 : 1.0) * uniform(0.8, 1.2);
    PropagationTerm t;
    t.kind = TermKind::Conditional;
    t.coefficients = {{dep, 1.0}, {src, -slope}};
    t.target = mean[static_cast<std::size_t>(dep)] - slope * mean[static_cast<std::size_t>(src)] + uniform(-0.02, 0.02);
    t.sigma = sigma();
    t.weight = 1.0 / t.sigma;
    t.conditional = c;
    t.label = "P(" + std::to_string(dep) + " | " + std::to_string(src) + ")";
    p.terms.push_back(t);
  }
  for (int v = 0; v < n; ++v) {
    if (unit(rng) >= o.marginal_fraction) continue;
    PropagationTerm t;
    t.kind = TermKind::Marginal;
    t.coefficients = {{v, 1.0}};
    t.target = mean[static_cast<std::size_t>(v)];
    t.sigma = sigma();
    t.weight = 1.0 / t.sigma;
    t.label = "P(" + std::to_string(v) + ")";
    p.terms.push_back(t);
  }
  return p;
}

}  // namespace cohandle::test
