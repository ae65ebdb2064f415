#include "l1/smoothed_l1_ceres.h"

#include <cmath>
#include <memory>

#include <ceres/ceres.h>

#include "cohandle/core/format_number.h"

namespace cohandle::solvers {
namespace {

// r = a.x - b over one-dimensional parameter blocks, one per variable of the row.
class RowResidual : public ceres::CostFunction {
 public:
  explicit RowResidual(const L1Row& row) : row_(row) {
    set_num_residuals(1);
    for (std::size_t k = 0; k < row.coefficients.size(); ++k) mutable_parameter_block_sizes()->push_back(1);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    double r = -row_.target;
    for (std::size_t k = 0; k < row_.coefficients.size(); ++k) r += row_.coefficients[k].second * parameters[k][0];
    residuals[0] = r;
    if (jacobians) {
      for (std::size_t k = 0; k < row_.coefficients.size(); ++k) {
        if (jacobians[k]) jacobians[k][0] = row_.coefficients[k].second;
      }
    }
    return true;
  }

 private:
  const L1Row& row_;
};

// rho(s) = 2 w (sqrt(eps^2 + s) - eps); eps is changed between stages.
class SmoothedAbsoluteLoss : public ceres::LossFunction {
 public:
  SmoothedAbsoluteLoss(double weight, double sigma) : weight_(weight), sigma_(sigma) {}
  void set_smoothing(double smoothing) { eps_ = smoothing * sigma_; }

  void Evaluate(double s, double rho[3]) const override {
    const double q = eps_ * eps_ + s;
    const double root = std::sqrt(q);
    rho[0] = 2.0 * weight_ * (root - eps_);
    rho[1] = weight_ / root;
    rho[2] = -0.5 * weight_ / (q * root);
  }

 private:
  double weight_, sigma_, eps_ = 1.0;
};

}  // namespace

bool SmoothedL1Options::is_valid(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(smoothing_initial > 0.0) || !std::isfinite(smoothing_initial)) {
    return fail("smoothing_initial = " + format_number(smoothing_initial) + " must be > 0");
  }
  if (!(smoothing_final > 0.0) || !(smoothing_final <= smoothing_initial)) {
    return fail("smoothing_final = " + format_number(smoothing_final) + " must be > 0 and <= smoothing_initial = " +
                format_number(smoothing_initial));
  }
  if (!(smoothing_factor > 0.0 && smoothing_factor < 1.0)) {
    return fail("smoothing_factor = " + format_number(smoothing_factor) + " must lie in (0, 1)");
  }
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) return fail("tolerance = " + format_number(tolerance) + " must be > 0");
  if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + " must be >= 1");
  return true;
}

BlockReport solve_block_smoothed_ceres(const L1Block& block, std::vector<double>& x, const SmoothedL1Options& options) {
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (std::size_t j = 0; j < x.size(); ++j) {
    problem.AddParameterBlock(&x[j], 1);
    if (block.lower[j] == block.upper[j]) {
      // Ceres refuses equal bounds; such a variable is a constant at its (only feasible) value.
      x[j] = block.lower[j];
      problem.SetParameterBlockConstant(&x[j]);
      continue;
    }
    if (std::isfinite(block.lower[j])) problem.SetParameterLowerBound(&x[j], 0, block.lower[j]);
    if (std::isfinite(block.upper[j])) problem.SetParameterUpperBound(&x[j], 0, block.upper[j]);
  }
  std::vector<std::unique_ptr<SmoothedAbsoluteLoss>> losses;
  std::vector<double*> blocks;
  for (const L1Row& row : block.rows) {
    losses.push_back(std::make_unique<SmoothedAbsoluteLoss>(row.weight, row.sigma));
    blocks.clear();
    for (const auto& vc : row.coefficients) blocks.push_back(&x[static_cast<std::size_t>(vc.first)]);
    problem.AddResidualBlock(new RowResidual(row), losses.back().get(), blocks);
  }

  ceres::Solver::Options solver_options;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.num_threads = 1;
  solver_options.linear_solver_type = x.size() > 40 && ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)
                                          ? ceres::SPARSE_NORMAL_CHOLESKY
                                          : ceres::DENSE_QR;
  solver_options.function_tolerance = options.tolerance;
  solver_options.gradient_tolerance = options.tolerance;
  solver_options.parameter_tolerance = options.tolerance;

  BlockReport report;
  int budget = options.max_iterations;
  // Stages eps/sigma = initial, initial*factor, ... down to final (the last stage is exactly final).
  double smoothing = options.smoothing_initial;
  for (bool last = false; !last; smoothing *= options.smoothing_factor) {
    if (smoothing <= options.smoothing_final * (1.0 + 1e-12)) {
      smoothing = options.smoothing_final;
      last = true;
    }
    for (auto& loss : losses) loss->set_smoothing(smoothing);
    solver_options.max_num_iterations = budget;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    const int steps = summary.num_successful_steps + summary.num_unsuccessful_steps;
    report.iterations += steps;
    budget -= steps;
    if (summary.termination_type == ceres::FAILURE || summary.termination_type == ceres::USER_FAILURE) {
      report.status = BlockReport::Status::Failed;
      report.message = "Ceres failed at smoothing " + format_number(smoothing) + ": " + summary.message;
      return report;
    }
    if (summary.termination_type == ceres::NO_CONVERGENCE || budget <= 0) {
      if (!last || summary.termination_type == ceres::NO_CONVERGENCE) {
        report.status = BlockReport::Status::MaxIterations;
        report.message = "Ceres reached max_iterations = " + std::to_string(options.max_iterations) + " at smoothing " +
                         format_number(smoothing);
        return report;
      }
    }
  }
  return report;
}

}  // namespace cohandle::solvers
