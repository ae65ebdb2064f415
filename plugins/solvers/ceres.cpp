// ceres: YK14 §4.4 Eq. 4 / Eq. 6 solved with Ceres: the L1 terms smoothed
// (w sqrt(eps^2 + r^2)) and the smoothing driven towards zero, then polished onto the LP optimum.
#include "cohandle/error.h"
#include "cohandle/plugin/manifest.h"
#include "l1/l1_problem.h"
#include "l1/smoothed_l1_ceres.h"

namespace {

class CeresPropagator : public cohandle::Propagator {
 public:
  explicit CeresPropagator(const nlohmann::json& params) {
    options_.smoothing_initial = params.value("smoothing_initial", options_.smoothing_initial);
    options_.smoothing_final = params.value("smoothing_final", options_.smoothing_final);
    options_.smoothing_factor = params.value("smoothing_factor", options_.smoothing_factor);
    options_.tolerance = params.value("tolerance", options_.tolerance);
    options_.max_iterations = params.value("max_iterations", options_.max_iterations);
    polish_ = params.value("polish", polish_);
    std::string why;
    if (!options_.is_valid(&why)) throw cohandle::InputError("ceres: " + why);
  }

  cohandle::PropagationSolution solve(const cohandle::PropagationProblem& problem,
                                      const cohandle::StageContext&) override {
    return cohandle::solvers::solve_l1_yk14(
        problem, polish_,
        [this](const cohandle::solvers::L1Block& block, std::vector<double>& x) {
          return cohandle::solvers::solve_block_smoothed_ceres(block, x, options_);
        },
        "Ceres smoothed L1");
  }

 private:
  cohandle::solvers::SmoothedL1Options options_;
  bool polish_ = true;
};

}  // namespace

COHANDLE_PLUGIN("ceres", "1.0.0", "YK14 constraint propagation with Ceres (smoothed L1 with continuation)") {
  cohandle::solvers::SmoothedL1Options d;
  cohandle::ParamSchema schema;
  schema.add_double("smoothing_initial", d.smoothing_initial, "smoothing of the first stage, in units of each term's sigma",
                    1e-15, 1e3, "sigma");
  schema.add_double("smoothing_final", d.smoothing_final, "smoothing of the last stage, in units of each term's sigma",
                    1e-15, 1e3, "sigma");
  schema.add_double("smoothing_factor", d.smoothing_factor, "each stage multiplies the smoothing by this", 1e-6, 0.99);
  schema.add_double("tolerance", d.tolerance, "Ceres function, gradient and parameter tolerance of each stage", 1e-16, 1e-2);
  schema.add_int("max_iterations", d.max_iterations, "Ceres iterations over all stages, per independent block", 1);
  schema.add_bool("polish", true, "move the answer exactly onto the active set of the LP optimum afterwards");
  registrar.add<CeresPropagator>("ceres",
                                 "min sum w|a.x-b| (YK14 Eq. 4/6) with Ceres: smoothed |r| with continuation, "
                                 "then active-set polishing; fixed variables eliminated, bounds kept",
                                 schema);
}
