// sqp: YK14 §4.4 Eq. 4 / Eq. 6 solved as YK14 do, by sequential quadratic programming (NLopt's
// SLSQP) on the slack form of the L1 objective, fixed variables eliminated, bounds as NLopt
// bounds.
#include "cohandle/error.h"
#include "cohandle/plugin/manifest.h"
#include "l1/l1_problem.h"
#include "l1/slsqp_l1.h"

namespace {

class Sqp : public cohandle::Propagator {
 public:
  explicit Sqp(const nlohmann::json& params) {
    options_.tolerance = params.value("tolerance", options_.tolerance);
    options_.x_tolerance = params.value("x_tolerance", options_.x_tolerance);
    options_.max_iterations = params.value("max_iterations", options_.max_iterations);
    polish_ = params.value("polish", polish_);
    std::string why;
    if (!options_.is_valid(&why)) throw cohandle::InputError("sqp: " + why);
  }

  cohandle::PropagationSolution solve(const cohandle::PropagationProblem& problem,
                                      const cohandle::StageContext&) override {
    return cohandle::solvers::solve_l1_yk14(
        problem, polish_,
        [this](const cohandle::solvers::L1Block& block, std::vector<double>& x) {
          return cohandle::solvers::solve_block_slsqp(block, x, options_);
        },
        "SLSQP");
  }

 private:
  cohandle::solvers::SlsqpOptions options_;
  bool polish_ = true;
};

}  // namespace

COHANDLE_PLUGIN("sqp", "1.0.0", "YK14 constraint propagation by sequential quadratic programming (NLopt SLSQP)") {
  cohandle::solvers::SlsqpOptions d;
  cohandle::ParamSchema schema;
  schema.add_double("tolerance", d.tolerance, "SLSQP stops when a step changes the objective by less than this (relative)",
                    1e-16, 1e-2);
  schema.add_double("x_tolerance", d.x_tolerance, "SLSQP stops when a step changes the variables by less than this (relative)",
                    1e-16, 1e-2);
  schema.add_int("max_iterations", d.max_iterations, "SLSQP evaluations per independent block of variables", 1);
  schema.add_bool("polish", true, "move the answer exactly onto the active set of the LP optimum afterwards");
  registrar.add<Sqp>("sqp",
                     "min sum w|a.x-b| (YK14 Eq. 4/6) by SLSQP on its slack form; fixed variables eliminated, "
                     "bounds kept",
                     schema);
}
