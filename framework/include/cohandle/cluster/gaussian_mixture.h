#pragma once
// Semi-supervised Gaussian mixture (the alternative YK14 §4.2 compares its mean shift with):
// EM on feature vectors where every must-link group (seed cluster) takes one component.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"

namespace cohandle {

enum class CovarianceType { Diagonal, Full };

struct COHANDLE_EXPORT GaussianMixtureOptions {
  int components = 0;                  ///< model order; 0 = chosen by BIC in [min_components, max_components]; >= 0
  int min_components = 1;              ///< smallest order tried by BIC; >= 1
  int max_components = 10;             ///< largest order tried by BIC; >= min_components
  CovarianceType covariance = CovarianceType::Diagonal;
  double regularization = 1e-3;        ///< added to every covariance's diagonal; feature units^2; > 0
  int max_iterations = 200;            ///< EM iterations per start; >= 1
  double tolerance = 1e-7;             ///< EM stops when the log-likelihood gains less per point; > 0
  int initializations = 4;             ///< k-means++ starts per order, the most likely kept; >= 1
  /// False, naming the option, its value and the bound, when an option is out of range.
  bool is_valid(std::string* why) const;
};

struct GaussianMixtureFit {
  int components = 0;
  Eigen::VectorXd weights;                 ///< #components mixing weights, summing to 1
  Eigen::MatrixXd means;                   ///< #components x d
  std::vector<Eigen::MatrixXd> covariances;  ///< d x d each (diagonal ones as full matrices)
  std::vector<int> label;                  ///< #points most responsible component (lowest on ties)
  double log_likelihood = 0.0;             ///< Σ over groups of log Σ_k π_k Π_{i in group} N(x_i | k)
  double bic = 0.0;                        ///< -2 log_likelihood + parameters * ln(#points)
  int iterations = 0;
  bool converged = false;
};

/// Free parameters of a mixture of `k` Gaussians in `d` dimensions: (k - 1) weights, k d means
/// and k d (diagonal) or k d (d + 1) / 2 (full) covariance entries.
COHANDLE_EXPORT int gaussian_mixture_parameter_count(int k, int d, CovarianceType covariance);

/// Fits `k` components to `X` (#points x d) with must-link `group` ids (#points, any
/// integers). E step per group: its responsibilities are the normalised product of its
/// members' likelihoods (in log space); M step with every member weighted by its group's
/// responsibility; mixing weights are the mean responsibility over groups. Starts from
/// `options.initializations` k-means++ seedings over the group means drawn from streams derived
/// from `seed`, each refined by Lloyd iterations whose clusters give the starting weights, means
/// and covariances, and keeps the most likely fit. k is capped by the number of groups.
/// Deterministic. Throws std::invalid_argument for invalid options, k < 1, or mismatched sizes.
COHANDLE_EXPORT GaussianMixtureFit fit_gaussian_mixture(const Eigen::MatrixXd& X, const std::vector<int>& group, int k,
                                                        const GaussianMixtureOptions& options, unsigned long long seed);

/// fit_gaussian_mixture with options.components, or when it is 0 the order of lowest BIC in
/// [min_components, max_components] (capped by the number of groups; the smaller order on
/// ties). The fits run on up to `threads` threads; the result does not depend on the count.
/// An empty X gives a fit with 0 components.
COHANDLE_EXPORT GaussianMixtureFit gaussian_mixture(const Eigen::MatrixXd& X, const std::vector<int>& group,
                                                    const GaussianMixtureOptions& options, unsigned long long seed,
                                                    int threads);

}  // namespace cohandle
