// The three propagator plugins (sqp, ceres, he-sun), through the plugin host, on hand-made L1
// problems with known optima and on seeded random problems shaped like real ones.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <functional>
#include <random>
#include <string>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/params/resolve_params.h"
#include "cohandle/plugin/plugin_host.h"
#include "solvers/random_propagation_problem.h"
#include "support/plugin_stages.h"

namespace cohandle {
namespace {

PluginHost& host() { return test::build_plugin_host(); }

std::shared_ptr<Propagator> make(const std::string& name, const nlohmann::json& params = nlohmann::json::object()) {
  return test::make_stage<Propagator>(host(), StageKind::Propagate, name, params);
}

PropagationSolution solve(const std::string& name, const PropagationProblem& p,
                          const nlohmann::json& params = nlohmann::json::object()) {
  check_propagation_problem(p);
  return make(name, params)->solve(p, StageContext());
}

PropagationVariable free_variable(double current, int handle = 2) {
  PropagationVariable v;
  v.handle = handle;
  v.current = current;
  return v;
}

PropagationVariable fixed_variable(double current, double value, HandleRole role = HandleRole::UserEdited) {
  PropagationVariable v;
  v.handle = 0;
  v.role = role;
  v.current = current;
  v.fixed = true;
  v.fixed_value = value;
  return v;
}

PropagationTerm term(TermKind kind, std::vector<std::pair<int, double>> coefficients, double target, double sigma) {
  PropagationTerm t;
  t.kind = kind;
  t.coefficients = std::move(coefficients);
  t.target = target;
  t.sigma = sigma;
  t.weight = 1.0 / sigma;
  return t;
}

PropagationTerm marginal(int v, double target, double sigma) { return term(TermKind::Marginal, {{v, 1.0}}, target, sigma); }

double hs19_objective(const PropagationSolution& s) {
  const std::string key = "hs19_objective_after=";
  const std::size_t at = s.message.find(key);
  if (at == std::string::npos) throw std::runtime_error("no HS19 objective in: " + s.message);
  return std::stod(s.message.substr(at + key.size()));
}

// The exact optimum of a small problem by enumeration: an L1 optimum is attained at a vertex, a
// point where n of the hyperplanes (a term at zero residual, a variable at a bound) meet, n being
// the number of free variables.
double optimum_by_enumeration(const PropagationProblem& p) {
  std::vector<int> free;
  for (std::size_t i = 0; i < p.variables.size(); ++i) {
    if (!p.variables[i].fixed) free.push_back(static_cast<int>(i));
  }
  const int n = static_cast<int>(free.size());
  std::vector<Eigen::VectorXd> normals;
  std::vector<double> offsets;
  for (const PropagationTerm& t : p.terms) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
    double b = t.target;
    for (const auto& [v, c] : t.coefficients) {
      const PropagationVariable& var = p.variables[static_cast<std::size_t>(v)];
      if (var.fixed) {
        b -= c * var.fixed_value;
      } else {
        a[std::find(free.begin(), free.end(), v) - free.begin()] += c;
      }
    }
    normals.push_back(a);
    offsets.push_back(b);
  }
  for (int k = 0; k < n; ++k) {
    const PropagationVariable& var = p.variables[static_cast<std::size_t>(free[static_cast<std::size_t>(k)])];
    for (double bound : {var.lower, var.upper}) {
      if (!std::isfinite(bound)) continue;
      normals.push_back(Eigen::VectorXd::Unit(n, k));
      offsets.push_back(bound);
    }
  }
  double best = propagation_objective(p, propagation_start(p));
  const int h = static_cast<int>(normals.size());
  std::vector<int> pick(static_cast<std::size_t>(n));
  std::function<void(int, int)> choose = [&](int depth, int from) {
    if (depth == n) {
      Eigen::MatrixXd M(n, n);
      Eigen::VectorXd rhs(n);
      for (int r = 0; r < n; ++r) {
        M.row(r) = normals[static_cast<std::size_t>(pick[static_cast<std::size_t>(r)])].transpose();
        rhs[r] = offsets[static_cast<std::size_t>(pick[static_cast<std::size_t>(r)])];
      }
      Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
      if (!lu.isInvertible()) return;
      const Eigen::VectorXd y = lu.solve(rhs);
      std::vector<double> values = propagation_start(p);
      for (int k = 0; k < n; ++k) {
        const PropagationVariable& var = p.variables[static_cast<std::size_t>(free[static_cast<std::size_t>(k)])];
        if (y[k] < var.lower - 1e-12 || y[k] > var.upper + 1e-12) return;
        values[static_cast<std::size_t>(free[static_cast<std::size_t>(k)])] = std::min(std::max(y[k], var.lower), var.upper);
      }
      best = std::min(best, propagation_objective(p, values));
      return;
    }
    for (int c = from; c < h; ++c) {
      pick[static_cast<std::size_t>(depth)] = c;
      choose(depth + 1, c + 1);
    }
  };
  choose(0, 0);
  return best;
}

// 2 or 3 free DOFs and one user-edited DOF; a marginal on every free DOF, conditionals with slopes
// near +-1 between random pairs, sigmas in [1e-3, 1], some bounds.
PropagationProblem small_random_problem(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto sigma = [&] { return std::pow(10.0, -3.0 * unit(rng)); };
  PropagationProblem p;
  p.variables.push_back(fixed_variable(0.2, 0.2 + unit(rng) - 0.5));
  const int n = 2 + static_cast<int>(seed % 2);
  for (int k = 0; k < n; ++k) {
    PropagationVariable v = free_variable(unit(rng) - 0.5, 2 + k);
    if (unit(rng) < 0.5) {
      v.lower = v.current - 0.1 * unit(rng);
      v.upper = v.current + 0.1 * unit(rng);
    }
    p.variables.push_back(v);
    p.terms.push_back(marginal(k + 1, unit(rng) - 0.5, sigma()));
  }
  const int conditionals = 2 + static_cast<int>(unit(rng) * 3.0);
  for (int c = 0; c < conditionals; ++c) {
    const int dep = 1 + static_cast<int>(unit(rng) * n) % n;
    int src = static_cast<int>(unit(rng) * n) % n;
    if (src >= dep) ++src;
    const double slope = (unit(rng) < 0.5 ? -1.0 : 1.0) * (0.8 + 0.4 * unit(rng));
    p.terms.push_back(term(TermKind::Conditional, {{dep, 1.0}, {src, -slope}}, 0.5 * (unit(rng) - 0.5), sigma()));
  }
  return p;
}

// small_random_problem with identities: statistics at the min_sigma floor (sigma 1e-6, weight
// 1e6) that tie two free DOFs, or a free DOF to the user-edited one, with slopes of exactly 1 or
// near it, in chains and cycles, so that bounds sometimes keep one of them from holding.
PropagationProblem small_identity_problem(std::uint64_t seed) {
  PropagationProblem p = small_random_problem(seed);
  std::mt19937_64 rng(seed + 1000);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n = static_cast<int>(p.variables.size());  // variable 0 is the user's
  const int identities = 2 + static_cast<int>(seed % 3);
  for (int k = 0; k < identities; ++k) {
    const int dep = 1 + static_cast<int>(unit(rng) * (n - 1)) % (n - 1);
    int src = static_cast<int>(unit(rng) * (n - 1)) % (n - 1);
    if (src >= dep) ++src;
    const double slope = unit(rng) < 0.5 ? 1.0 : 1.0 + 1e-4 * (unit(rng) - 0.5);
    const double offset = unit(rng) < 0.5 ? 0.0 : 0.05 * (unit(rng) - 0.5);
    p.terms.push_back(term(TermKind::Conditional, {{dep, 1.0}, {src, -slope}}, offset, 1e-6));
  }
  return p;
}

void expect_feasible(const PropagationProblem& p, const PropagationSolution& s) {
  ASSERT_EQ(s.values.size(), p.variables.size());
  for (std::size_t i = 0; i < p.variables.size(); ++i) {
    const PropagationVariable& v = p.variables[i];
    ASSERT_TRUE(std::isfinite(s.values[i])) << i;
    if (v.fixed) {
      EXPECT_EQ(s.values[i], v.fixed_value) << "fixed variable " << i;
    } else {
      EXPECT_GE(s.values[i], v.lower) << i;
      EXPECT_LE(s.values[i], v.upper) << i;
    }
  }
  EXPECT_DOUBLE_EQ(s.objective_before, propagation_objective(p, propagation_start(p)));
  EXPECT_DOUBLE_EQ(s.objective_after, propagation_objective(p, s.values));
  EXPECT_GE(s.seconds, 0.0);
  EXPECT_GE(s.iterations, 0);
}

class Solvers : public ::testing::TestWithParam<std::string> {};

TEST_P(Solvers, find_the_median) {
  PropagationProblem p;
  p.variables = {free_variable(0.0)};
  p.terms = {marginal(0, 1.0, 1.0), marginal(0, 2.0, 1.0), marginal(0, 7.0, 1.0)};
  const PropagationSolution s = solve(GetParam(), p);
  expect_feasible(p, s);
  EXPECT_EQ(s.status, "converged");
  EXPECT_NEAR(s.values[0], 2.0, 1e-9);
  EXPECT_NEAR(s.objective_after, 6.0, 1e-9);
  EXPECT_NEAR(s.objective_before, 10.0, 1e-12);
}

TEST_P(Solvers, find_a_weighted_median) {
  // YK14 weights 3, 1, 1 and HS19 weights 9, 1, 1: both put x at the heavy term's target.
  PropagationProblem p;
  p.variables = {free_variable(3.0)};
  p.terms = {marginal(0, 0.0, 1.0 / 3.0), marginal(0, 5.0, 1.0), marginal(0, 6.0, 1.0)};
  const PropagationSolution s = solve(GetParam(), p);
  expect_feasible(p, s);
  EXPECT_EQ(s.status, "converged");
  EXPECT_NEAR(s.values[0], 0.0, 1e-9);
  EXPECT_NEAR(s.objective_after, 11.0, 1e-8);
}

TEST_P(Solvers, propagate_a_chain_of_conditionals) {
  // x1 fixed at 2 by the user; x2 ~ 2 x1 + 1 and x3 ~ x2 - 1 (sigma 0.1) against a weak marginal
  // pulling x2 to 0 (sigma 10): x2 = 5, x3 = 4.
  PropagationProblem p;
  p.variables = {fixed_variable(1.0, 2.0), free_variable(0.5), free_variable(-0.5, 3)};
  p.terms = {term(TermKind::Conditional, {{1, 1.0}, {0, -2.0}}, 1.0, 0.1),
             term(TermKind::Conditional, {{2, 1.0}, {1, -1.0}}, -1.0, 0.1), marginal(1, 0.0, 10.0)};
  const PropagationSolution s = solve(GetParam(), p);
  expect_feasible(p, s);
  EXPECT_EQ(s.status, "converged");
  EXPECT_EQ(s.values[0], 2.0);
  EXPECT_NEAR(s.values[1], 5.0, 1e-9);
  EXPECT_NEAR(s.values[2], 4.0, 1e-9);
  EXPECT_NEAR(s.objective_after, 0.5, 1e-9);
}

TEST_P(Solvers, stop_at_a_bound) {
  PropagationProblem p;
  p.variables = {free_variable(0.0), free_variable(0.0)};
  p.variables[0].lower = -1.0;
  p.variables[0].upper = 1.0;
  // x0 wants 3 but may not exceed 1; x1 follows x0 (x1 ~ x0).
  p.terms = {marginal(0, 3.0, 0.5), term(TermKind::Conditional, {{1, 1.0}, {0, -1.0}}, 0.0, 0.01)};
  const PropagationSolution s = solve(GetParam(), p);
  expect_feasible(p, s);
  EXPECT_EQ(s.status, "converged");
  EXPECT_DOUBLE_EQ(s.values[0], 1.0);
  EXPECT_NEAR(s.values[1], 1.0, 1e-9);
  EXPECT_NEAR(s.objective_after, 4.0, 1e-8);
}

TEST_P(Solvers, return_the_start_without_terms_or_free_variables) {
  PropagationProblem p;
  p.variables = {fixed_variable(1.0, 1.5), free_variable(0.25)};
  PropagationSolution s = solve(GetParam(), p);
  expect_feasible(p, s);
  EXPECT_EQ(s.status, "converged");
  EXPECT_EQ(s.values, propagation_start(p));
  EXPECT_EQ(s.iterations, 0);
  EXPECT_EQ(s.objective_after, 0.0);

  p.variables = {fixed_variable(1.0, 1.5), fixed_variable(0.0, 0.0, HandleRole::Anchored)};
  p.terms = {term(TermKind::Conditional, {{1, 1.0}, {0, -1.0}}, 0.0, 0.5)};
  s = solve(GetParam(), p);
  expect_feasible(p, s);
  EXPECT_EQ(s.status, "converged");
  EXPECT_EQ(s.values, propagation_start(p));
  EXPECT_NEAR(s.objective_after, 3.0, 1e-12);

  s = solve(GetParam(), PropagationProblem());
  EXPECT_EQ(s.status, "converged");
  EXPECT_TRUE(s.values.empty());
}

TEST_P(Solvers, reach_the_optimum_found_by_vertex_enumeration) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const PropagationProblem p = small_random_problem(seed);
    const double optimum = optimum_by_enumeration(p);
    const PropagationSolution s = solve(GetParam(), p);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + s.message);
    expect_feasible(p, s);
    EXPECT_EQ(s.status, "converged");
    if (GetParam() != "he-sun") {
      EXPECT_LE(s.objective_after, optimum * (1.0 + 1e-9) + 1e-12) << "optimum " << optimum;
    }
  }
}

TEST_P(Solvers, reach_the_optimum_with_identities_found_by_vertex_enumeration) {
  // The identities are substituted as equalities before the method runs; where a bound keeps one
  // from holding, the certificate must refuse the substitution and the full block be finished.
  int broken = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const PropagationProblem p = small_identity_problem(seed);
    const double optimum = optimum_by_enumeration(p);
    const PropagationSolution s = solve(GetParam(), p);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + s.message);
    expect_feasible(p, s);
    EXPECT_EQ(s.status, "converged");
    if (GetParam() != "he-sun") {
      EXPECT_NEAR(s.objective_after, optimum, 1e-6 * optimum + 1e-9);
      broken += optimum > 1e3 ? 1 : 0;  // an identity violated by more than 1e-3 at the optimum
    }
  }
  if (GetParam() != "he-sun") {
    EXPECT_GE(broken, 1);  // the fallback was exercised
  }
}

TEST_P(Solvers, substitute_identities_and_finish_where_a_bound_breaks_them) {
  // The user sets u = 1.15; r1, r2, r3 are tied to it and to each other by identities (a cycle),
  // and pulled toward 1 by marginals (sigma 0.1). r3 may not exceed 1.1, so not every identity
  // can hold: r1 = r2 = r3 = 1.1 costs 1e6 (0.05 + 0.05) + 10 (3 x 0.1) = 100003, less than
  // keeping r1 = r2 at 1.15 (100004).
  PropagationProblem p;
  p.variables = {fixed_variable(1.0, 1.15), free_variable(1.0), free_variable(1.0), free_variable(1.0)};
  p.variables[3].upper = 1.1;
  p.terms = {term(TermKind::Conditional, {{1, 1.0}, {0, -1.0}}, 0.0, 1e-6),
             term(TermKind::Conditional, {{2, 1.0}, {1, -1.0}}, 0.0, 1e-6),
             term(TermKind::Conditional, {{3, 1.0}, {2, -1.0}}, 0.0, 1e-6),
             term(TermKind::Conditional, {{3, 1.0}, {0, -1.0}}, 0.0, 1e-6),
             marginal(1, 1.0, 0.1), marginal(2, 1.0, 0.1), marginal(3, 1.0, 0.1)};
  const PropagationSolution s = solve(GetParam(), p);
  SCOPED_TRACE(s.message);
  expect_feasible(p, s);
  EXPECT_EQ(s.status, "converged");
  if (GetParam() != "he-sun") {
    EXPECT_NEAR(s.objective_after, 100003.0, 1e-6);
    for (int v = 1; v <= 3; ++v) EXPECT_NEAR(s.values[static_cast<std::size_t>(v)], 1.1, 1e-12) << v;
  }
}

TEST(HeSun, reaches_the_inverse_variance_optimum_found_by_vertex_enumeration) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    PropagationProblem p = small_random_problem(seed);
    const PropagationSolution s = solve("he-sun", p);
    for (PropagationTerm& t : p.terms) t.weight = 1.0 / (t.sigma * t.sigma);  // HS19 weights
    const double optimum = optimum_by_enumeration(p);
    EXPECT_LE(propagation_objective(p, s.values), optimum * (1.0 + 1e-9) + 1e-12) << "seed " << seed;
    EXPECT_NEAR(hs19_objective(s), propagation_objective(p, s.values), 1e-9 * (1.0 + optimum));
  }
}

TEST_P(Solvers, keep_fixed_values_and_bounds_and_improve_on_random_problems) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    test::RandomProblemOptions o;
    o.handles = 3 + static_cast<int>(seed % 10);
    o.bounded_fraction = 0.5;
    const PropagationProblem p = test::random_propagation_problem(seed, o);
    const PropagationSolution s = solve(GetParam(), p);
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + s.message);
    expect_feasible(p, s);
    EXPECT_EQ(s.status, "converged");
    if (GetParam() != "he-sun") {
      EXPECT_LE(s.objective_after, s.objective_before);
    }
  }
}

TEST_P(Solvers, are_deterministic) {
  const PropagationProblem p = test::random_propagation_problem(77);
  const auto stage = make(GetParam());
  StageContext one, two;
  two.threads = 2;
  two.seed = 99;
  const PropagationSolution a = stage->solve(p, one);
  const PropagationSolution b = make(GetParam())->solve(p, two);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.objective_after, b.objective_after);
}

TEST_P(Solvers, report_max_iterations_with_a_feasible_point) {
  const PropagationProblem p = test::random_propagation_problem(5);
  const PropagationSolution s = solve(GetParam(), p, {{"max_iterations", 1}, {"polish", false}});
  expect_feasible(p, s);
  EXPECT_EQ(s.status, "max-iterations") << s.message;
  EXPECT_NE(s.message.find("max_iterations"), std::string::npos) << s.message;
}

TEST_P(Solvers, reject_bad_parameters) {
  const StageInfo* info = host().find_stage(StageKind::Propagate, GetParam());
  ASSERT_NE(info, nullptr);
  for (const nlohmann::json& bad : {nlohmann::json{{"tolerance", 0.0}}, nlohmann::json{{"max_iterations", 0}},
                                    nlohmann::json{{"tolerence", 1e-9}}, nlohmann::json{{"polish", "yes"}}}) {
    std::vector<ParamIssue> issues;
    resolve_params(info->schema, bad, &issues);
    EXPECT_FALSE(issues.empty()) << bad.dump();
  }
  // Values the schema cannot express are rejected when the stage is created.
  try {
    make(GetParam(), {{"max_iterations", -3}});
    FAIL() << "max_iterations = -3 accepted";
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("max_iterations = -3"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Propagators, Solvers, ::testing::Values("sqp", "ceres", "he-sun", "lp"),
                         [](const auto& info) { return info.param == "he-sun" ? std::string("he_sun") : info.param; });

TEST(SqpAndCeres, agree_on_random_problems) {
  const auto sqp = make("sqp");
  const auto ceres = make("ceres");
  double worst = 0.0;
  for (std::uint64_t seed = 100; seed < 140; ++seed) {
    test::RandomProblemOptions o;
    o.handles = 3 + static_cast<int>(seed % 12);  // about 10 to 60 variables
    o.conditionals_per_variable = 1.0 + 0.1 * static_cast<double>(seed % 10);
    o.marginal_fraction = 0.2 + 0.05 * static_cast<double>(seed % 13);
    const PropagationProblem p = test::random_propagation_problem(seed, o);
    const PropagationSolution a = sqp->solve(p, StageContext());
    const PropagationSolution b = ceres->solve(p, StageContext());
    SCOPED_TRACE("seed " + std::to_string(seed) + ", " + std::to_string(p.variables.size()) + " variables: " +
                 a.message + " / " + b.message);
    EXPECT_EQ(a.status, "converged");
    EXPECT_EQ(b.status, "converged");
    for (const PropagationSolution* s : {&a, &b}) {
      // "<k> blocks, <k> certified optimal ...": every block carries an optimality certificate.
      const int blocks = std::stoi(s->message.substr(s->message.find(", ") + 2));
      EXPECT_NE(s->message.find(std::to_string(blocks) + (blocks == 1 ? " block, " : " blocks, ") + std::to_string(blocks) +
                                " certified optimal"),
                std::string::npos);
    }
    EXPECT_LE(a.objective_after, a.objective_before);
    EXPECT_LE(b.objective_after, b.objective_before);
    const double scale = std::max({a.objective_after, b.objective_after, 1e-12 * a.objective_before});
    const double relative = std::abs(a.objective_after - b.objective_after) / scale;
    EXPECT_LE(relative, 1e-6) << "sqp " << a.objective_after << ", ceres " << b.objective_after;
    worst = std::max(worst, relative);
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.3e", worst);
  RecordProperty("worst_relative_difference", text);
}

TEST(HeSun, weights_statistics_by_inverse_variance) {
  // YK14 weights 1/sigma: 2 for the term at 0 against 3 x 1 at 1, so sqp puts x at 1. HS19 weights
  // 1/sigma^2: 4 against 3, so he-sun puts x at 0.
  PropagationProblem p;
  p.variables = {free_variable(0.5)};
  p.terms = {marginal(0, 0.0, 0.5), marginal(0, 1.0, 1.0), marginal(0, 1.0, 1.0), marginal(0, 1.0, 1.0)};
  const PropagationSolution yk = solve("sqp", p);
  EXPECT_NEAR(yk.values[0], 1.0, 1e-9);
  for (const char* method : {"ceres", "sqp"}) {
    const PropagationSolution hs = solve("he-sun", p, {{"method", method}});
    expect_feasible(p, hs);
    EXPECT_NEAR(hs.values[0], 0.0, 1e-9) << method;
    EXPECT_NEAR(hs19_objective(hs), 3.0, 1e-8) << hs.message;
    EXPECT_NEAR(hs.objective_after, 3.0, 1e-8);  // reported with the YK14 weights
  }
}

TEST(HeSun, leaves_proximity_terms_out) {
  PropagationProblem p;
  p.variables = {free_variable(0.5)};
  p.terms = {marginal(0, 0.0, 0.5), term(TermKind::Proximity, {{0, 1.0}}, 2.0, 1.0)};
  p.terms[1].weight = 100.0;
  EXPECT_NEAR(solve("sqp", p).values[0], 2.0, 1e-9);
  const PropagationSolution hs = solve("he-sun", p);
  EXPECT_NEAR(hs.values[0], 0.0, 1e-9);
  EXPECT_NEAR(hs19_objective(hs), 0.0, 1e-9);
}

TEST(HeSun, both_methods_agree_on_random_problems) {
  const auto by_ceres = make("he-sun", {{"method", "ceres"}});
  const auto by_sqp = make("he-sun", {{"method", "sqp"}});
  for (std::uint64_t seed = 200; seed < 215; ++seed) {
    test::RandomProblemOptions o;
    o.handles = 3 + static_cast<int>(seed % 12);
    const PropagationProblem p = test::random_propagation_problem(seed, o);
    const PropagationSolution a = by_ceres->solve(p, StageContext());
    const PropagationSolution b = by_sqp->solve(p, StageContext());
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + a.message + " / " + b.message);
    EXPECT_EQ(a.status, "converged");
    EXPECT_EQ(b.status, "converged");
    const double fa = hs19_objective(a), fb = hs19_objective(b);
    EXPECT_LE(std::abs(fa - fb), 1e-6 * std::max({fa, fb, 1e-12})) << fa << " vs " << fb;
  }
}

TEST(Ceres, rejects_a_final_smoothing_above_the_initial_one) {
  try {
    make("ceres", {{"smoothing_initial", 1e-3}, {"smoothing_final", 1e-1}});
    FAIL() << "accepted";
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("smoothing_final"), std::string::npos) << e.what();
  }
}

TEST(HeSun, rejects_an_unknown_method) {
  try {
    make("he-sun", {{"method", "simplex"}});
    FAIL() << "accepted";
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("method = 'simplex'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cohandle
