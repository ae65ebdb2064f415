// he-sun: HS19 §5.1 Eq. 6, min sum_i (1/v_i) |m_i - s_i| subject to t_j = u_j: the statistics of
// the system-manipulated handles (Conditional and Marginal terms) weighted by 1/sigma^2 (v is a
// variance), the user-editing and system-anchored handles' DOFs held at their values. HS19 has no
// free-form proximity term; Proximity terms are left out. The problem is an LP like YK14's and is
// solved by the same internal L1 solvers.
#include <cstdio>

#include "cohandle/error.h"
#include "cohandle/plugin/manifest.h"
#include "l1/l1_problem.h"
#include "l1/slsqp_l1.h"
#include "l1/smoothed_l1_ceres.h"

namespace {

class HeSun : public cohandle::Propagator {
 public:
  explicit HeSun(const nlohmann::json& params) {
    const std::string method = params.value("method", std::string("ceres"));
    if (method == "sqp") {
      use_ceres_ = false;
    } else if (method != "ceres") {
      throw cohandle::InputError("he-sun: method = '" + method + "' must be 'ceres' or 'sqp'");
    }
    slsqp_.tolerance = smoothed_.tolerance = params.value("tolerance", smoothed_.tolerance);
    slsqp_.max_iterations = smoothed_.max_iterations = params.value("max_iterations", smoothed_.max_iterations);
    polish_ = params.value("polish", polish_);
    std::string why;
    if (!slsqp_.is_valid(&why) || !smoothed_.is_valid(&why)) throw cohandle::InputError("he-sun: " + why);
  }

  cohandle::PropagationSolution solve(const cohandle::PropagationProblem& problem,
                                      const cohandle::StageContext&) override {
    std::vector<double> weights;
    weights.reserve(problem.terms.size());
    for (const cohandle::PropagationTerm& term : problem.terms) {
      weights.push_back(term.kind == cohandle::TermKind::Proximity ? 0.0 : 1.0 / (term.sigma * term.sigma));
    }
    double before = 0.0, after = 0.0;
    cohandle::PropagationSolution s = cohandle::solvers::solve_l1(
        problem, weights, 1.0 / (cohandle::solvers::kEqualitySigma * cohandle::solvers::kEqualitySigma), polish_,
        [this](const cohandle::solvers::L1Block& block, std::vector<double>& x) {
          return use_ceres_ ? cohandle::solvers::solve_block_smoothed_ceres(block, x, smoothed_)
                            : cohandle::solvers::solve_block_slsqp(block, x, slsqp_);
        },
        &before, &after);
    // Full precision, so that the HS19 objective can be read back from the message exactly.
    char objectives[96];
    std::snprintf(objectives, sizeof objectives, "hs19_objective_before=%.17g hs19_objective_after=%.17g", before, after);
    s.message = std::string("HS19 Eq. 6 by ") + (use_ceres_ ? "Ceres smoothed L1" : "SLSQP") + ", " + objectives +
                ", " + s.message;
    return s;
  }

 private:
  cohandle::solvers::SlsqpOptions slsqp_;
  cohandle::solvers::SmoothedL1Options smoothed_;
  bool use_ceres_ = true;
  bool polish_ = true;
};

}  // namespace

COHANDLE_PLUGIN("he-sun", "1.0.0", "HS19 constraint propagation (Eq. 6: variance-weighted L1)") {
  cohandle::solvers::SmoothedL1Options d;
  cohandle::ParamSchema schema;
  schema.add_enum("method", "ceres", {"ceres", "sqp"}, "internal L1 solver: Ceres smoothed L1 or NLopt SLSQP");
  schema.add_double("tolerance", d.tolerance, "the solver's stopping tolerance (relative)", 1e-16, 1e-2);
  schema.add_int("max_iterations", d.max_iterations, "solver iterations per independent block of variables", 1);
  schema.add_bool("polish", true, "move the answer exactly onto the active set of the LP optimum afterwards");
  registrar.add<HeSun>("he-sun",
                       "min sum (1/sigma^2)|m-s| over conditionals and marginals (HS19 Eq. 6), user and anchored "
                       "DOFs fixed; proximity terms left out",
                       schema);
}
