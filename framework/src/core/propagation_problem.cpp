#include <cmath>
#include <string>

#include "cohandle/error.h"
#include "cohandle/stages/propagator.h"

namespace cohandle {

std::string to_string(TermKind kind) {
  switch (kind) {
    case TermKind::Conditional: return "conditional";
    case TermKind::Marginal: return "marginal";
    case TermKind::Proximity: return "proximity";
  }
  return "unknown";
}

double propagation_objective(const PropagationProblem& problem, const std::vector<double>& values) {
  double total = 0.0;
  for (const PropagationTerm& term : problem.terms) {
    double r = -term.target;
    for (const auto& [v, c] : term.coefficients) r += c * values.at(static_cast<std::size_t>(v));
    total += term.weight * std::abs(r);
  }
  return total;
}

std::vector<double> propagation_start(const PropagationProblem& problem) {
  std::vector<double> x(problem.variables.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const PropagationVariable& v = problem.variables[i];
    x[i] = v.fixed ? v.fixed_value : v.current;
  }
  return x;
}

void check_propagation_problem(const PropagationProblem& problem) {
  const int n = static_cast<int>(problem.variables.size());
  for (int i = 0; i < n; ++i) {
    const PropagationVariable& v = problem.variables[static_cast<std::size_t>(i)];
    const std::string where = "propagation variable " + std::to_string(i) + " (handle " + std::to_string(v.handle) +
                              ", " + to_string(v.dof) + ")";
    if (!std::isfinite(v.current) || (v.fixed && !std::isfinite(v.fixed_value))) {
      throw InputError(where + ": its value is not finite");
    }
    if (std::isnan(v.lower) || std::isnan(v.upper)) throw InputError(where + ": a bound is NaN");
    if (!v.fixed) {
      if (v.lower > v.upper) throw InputError(where + ": lower bound above upper bound");
      if (v.current < v.lower || v.current > v.upper) {
        throw InputError(where + ": its current value lies outside its bounds");
      }
    }
  }
  for (std::size_t t = 0; t < problem.terms.size(); ++t) {
    const PropagationTerm& term = problem.terms[t];
    const std::string where = "propagation term " + std::to_string(t) + " (" + term.label + ")";
    if (term.coefficients.empty()) throw InputError(where + ": it has no coefficients");
    for (const auto& [v, c] : term.coefficients) {
      if (v < 0 || v >= n) throw InputError(where + ": it names variable " + std::to_string(v) + ", which does not exist");
      if (!std::isfinite(c)) throw InputError(where + ": a coefficient is not finite");
    }
    if (!std::isfinite(term.target)) throw InputError(where + ": its target is not finite");
    if (!std::isfinite(term.weight) || term.weight <= 0) throw InputError(where + ": its weight must be positive and finite");
    if (!std::isfinite(term.sigma) || term.sigma <= 0) throw InputError(where + ": its sigma must be positive and finite");
  }
}

}  // namespace cohandle
