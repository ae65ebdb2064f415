#include "cohandle/core/format_number.h"
#include "cohandle/cluster/gaussian_mixture.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "cohandle/core/parallel.h"

namespace cohandle {

namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double uniform01(std::mt19937_64& engine) { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }

double log_sum_exp(const Eigen::VectorXd& v) {
  const double top = v.maxCoeff();
  if (!std::isfinite(top)) return top;
  return top + std::log((v.array() - top).exp().sum());
}

struct Groups {
  std::vector<int> of;                   // compact group per point
  std::vector<std::vector<int>> members;
};

Groups make_groups(const std::vector<int>& group) {
  Groups g;
  std::map<int, int> index;
  g.of.resize(group.size());
  for (std::size_t i = 0; i < group.size(); ++i) {
    g.of[i] = index.emplace(group[i], static_cast<int>(index.size())).first->second;
  }
  g.members.resize(index.size());
  for (std::size_t i = 0; i < group.size(); ++i) g.members[static_cast<std::size_t>(g.of[i])].push_back(static_cast<int>(i));
  return g;
}

// log N(x_i | μ_k, Σ_k) for every point and component (#points x k).
Eigen::MatrixXd log_densities(const Eigen::MatrixXd& X, const Eigen::MatrixXd& means,
                              const std::vector<Eigen::MatrixXd>& cov, CovarianceType type) {
  const Eigen::Index n = X.rows(), d = X.cols(), k = means.rows();
  Eigen::MatrixXd L(n, k);
  for (Eigen::Index c = 0; c < k; ++c) {
    const Eigen::MatrixXd centred = X.rowwise() - means.row(c);
    if (type == CovarianceType::Diagonal) {
      const Eigen::VectorXd var = cov[static_cast<std::size_t>(c)].diagonal();
      const double log_det = var.array().log().sum();
      const Eigen::VectorXd maha = centred.array().square().matrix() * var.cwiseInverse();
      L.col(c) = (-0.5 * (maha.array() + log_det + static_cast<double>(d) * kLog2Pi)).matrix();
    } else {
      Eigen::LLT<Eigen::MatrixXd> llt(cov[static_cast<std::size_t>(c)]);
      const Eigen::MatrixXd lower = llt.matrixL();
      const double log_det = 2.0 * lower.diagonal().array().log().sum();
      const Eigen::MatrixXd solved = llt.matrixL().solve(centred.transpose());
      const Eigen::VectorXd maha = solved.colwise().squaredNorm().transpose();
      L.col(c) = (-0.5 * (maha.array() + log_det + static_cast<double>(d) * kLog2Pi)).matrix();
    }
  }
  return L;
}

// One EM run from a k-means++ seeding drawn from `stream`.
GaussianMixtureFit run_em(const Eigen::MatrixXd& X, const Groups& groups, int k, const GaussianMixtureOptions& options,
                          std::uint64_t stream) {
  const Eigen::Index n = X.rows(), d = X.cols();
  const std::size_t G = groups.members.size();
  Eigen::MatrixXd group_mean(static_cast<Eigen::Index>(G), d);
  Eigen::VectorXd group_size(static_cast<Eigen::Index>(G));
  for (std::size_t g = 0; g < G; ++g) {
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(d);
    for (int i : groups.members[g]) sum += X.row(i);
    group_size[static_cast<Eigen::Index>(g)] = static_cast<double>(groups.members[g].size());
    group_mean.row(static_cast<Eigen::Index>(g)) = sum / group_size[static_cast<Eigen::Index>(g)];
  }

  // k-means++ over the group means, each weighted by its size.
  std::mt19937_64 engine(stream);
  std::vector<int> chosen;
  auto draw = [&](const Eigen::VectorXd& weight) {
    const double total = weight.sum();
    if (!(total > 0.0)) {
      for (std::size_t g = 0; g < G; ++g) {
        if (std::find(chosen.begin(), chosen.end(), static_cast<int>(g)) == chosen.end()) return static_cast<int>(g);
      }
      return 0;
    }
    double pick = uniform01(engine) * total;
    for (Eigen::Index g = 0; g < weight.size(); ++g) {
      pick -= weight[g];
      if (pick < 0.0 && weight[g] > 0.0) return static_cast<int>(g);
    }
    for (Eigen::Index g = weight.size() - 1; g >= 0; --g) {
      if (weight[g] > 0.0) return static_cast<int>(g);
    }
    return 0;
  };
  chosen.push_back(draw(group_size));
  Eigen::VectorXd nearest = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(G), std::numeric_limits<double>::infinity());
  while (static_cast<int>(chosen.size()) < k) {
    const Eigen::RowVectorXd last = group_mean.row(chosen.back());
    for (std::size_t g = 0; g < G; ++g) {
      nearest[static_cast<Eigen::Index>(g)] =
          std::min(nearest[static_cast<Eigen::Index>(g)], (group_mean.row(static_cast<Eigen::Index>(g)) - last).squaredNorm());
    }
    chosen.push_back(draw(nearest.cwiseProduct(group_size)));
  }

  const Eigen::RowVectorXd global_mean = X.colwise().mean();
  const Eigen::MatrixXd global_centred = X.rowwise() - global_mean;
  Eigen::MatrixXd global_cov = global_centred.transpose() * global_centred / static_cast<double>(n);
  if (options.covariance == CovarianceType::Diagonal) global_cov = Eigen::MatrixXd(global_cov.diagonal().asDiagonal());
  global_cov += options.regularization * Eigen::MatrixXd::Identity(d, d);

  // Lloyd iterations on the group means (each weighted by its size) refine the seeding, and the
  // components start from the resulting clusters. Starting every component with the global
  // covariance instead lets EM settle with one component spanning separated groups.
  Eigen::MatrixXd centre(k, d);
  for (int c = 0; c < k; ++c) centre.row(c) = group_mean.row(chosen[static_cast<std::size_t>(c)]);
  std::vector<int> assign(G, -1);
  for (int pass = 0; pass < 100; ++pass) {
    bool changed = false;
    for (std::size_t g = 0; g < G; ++g) {
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c) {
        const double dist = (group_mean.row(static_cast<Eigen::Index>(g)) - centre.row(c)).squaredNorm();
        if (dist < best_d) {
          best_d = dist;
          best = c;
        }
      }
      if (assign[g] != best) {
        assign[g] = best;
        changed = true;
      }
    }
    if (!changed) break;
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(k, d);
    Eigen::VectorXd mass = Eigen::VectorXd::Zero(k);
    for (std::size_t g = 0; g < G; ++g) {
      sum.row(assign[g]) += group_size[static_cast<Eigen::Index>(g)] * group_mean.row(static_cast<Eigen::Index>(g));
      mass[assign[g]] += group_size[static_cast<Eigen::Index>(g)];
    }
    for (int c = 0; c < k; ++c) {
      if (mass[c] > 0.0) centre.row(c) = sum.row(c) / mass[c];  // an emptied centre stays put
    }
  }

  GaussianMixtureFit fit;
  fit.components = k;
  fit.means = centre;
  fit.weights = Eigen::VectorXd::Zero(k);
  fit.covariances.assign(static_cast<std::size_t>(k), global_cov);
  for (int c = 0; c < k; ++c) {
    Eigen::MatrixXd second = Eigen::MatrixXd::Zero(d, d);
    double count = 0.0;
    for (std::size_t g = 0; g < G; ++g) {
      if (assign[g] != c) continue;
      fit.weights[c] += 1.0;
      for (int i : groups.members[g]) {
        const Eigen::RowVectorXd delta = X.row(i) - centre.row(c);
        second += delta.transpose() * delta;
        count += 1.0;
      }
    }
    if (count > 0.0) {
      Eigen::MatrixXd cov = second / count;
      if (options.covariance == CovarianceType::Diagonal) cov = Eigen::MatrixXd(cov.diagonal().asDiagonal());
      fit.covariances[static_cast<std::size_t>(c)] = cov + options.regularization * Eigen::MatrixXd::Identity(d, d);
    }
  }
  // A component that took no group keeps a small share so that EM can still use it.
  fit.weights = (fit.weights.array() + 1e-3).matrix();
  fit.weights /= fit.weights.sum();

  Eigen::MatrixXd resp(static_cast<Eigen::Index>(G), k);
  double previous = -std::numeric_limits<double>::infinity();
  for (int it = 1; it <= options.max_iterations; ++it) {
    // E step on groups.
    const Eigen::MatrixXd point_log = log_densities(X, fit.means, fit.covariances, options.covariance);
    double total = 0.0;
    const Eigen::VectorXd log_weight = fit.weights.array().max(1e-300).log().matrix();
    for (std::size_t g = 0; g < G; ++g) {
      Eigen::VectorXd joint = log_weight;
      for (int i : groups.members[g]) joint += point_log.row(i).transpose();
      const double norm = log_sum_exp(joint);
      total += norm;
      resp.row(static_cast<Eigen::Index>(g)) = (joint.array() - norm).exp().matrix().transpose();
    }
    fit.log_likelihood = total;
    fit.iterations = it;
    if (std::abs(total - previous) <= options.tolerance * static_cast<double>(n)) {
      fit.converged = true;
      break;
    }
    previous = total;

    // M step: every point carries its group's responsibilities.
    Eigen::MatrixXd point_resp(n, k);
    for (Eigen::Index i = 0; i < n; ++i) point_resp.row(i) = resp.row(groups.of[static_cast<std::size_t>(i)]);
    fit.weights = resp.colwise().sum().transpose() / static_cast<double>(G);
    for (int c = 0; c < k; ++c) {
      const double mass = point_resp.col(c).sum();
      if (!(mass > 1e-10)) continue;  // an empty component keeps its parameters
      fit.means.row(c) = (point_resp.col(c).transpose() * X) / mass;
      const Eigen::MatrixXd centred = X.rowwise() - fit.means.row(c);
      Eigen::MatrixXd cov;
      if (options.covariance == CovarianceType::Diagonal) {
        const Eigen::VectorXd var = (centred.array().square().matrix().transpose() * point_resp.col(c)) / mass;
        cov = Eigen::MatrixXd(var.asDiagonal());
      } else {
        cov = centred.transpose() * point_resp.col(c).asDiagonal() * centred / mass;
        cov = 0.5 * (cov + cov.transpose());
      }
      cov += options.regularization * Eigen::MatrixXd::Identity(d, d);
      fit.covariances[static_cast<std::size_t>(c)] = cov;
    }
    fit.weights /= fit.weights.sum();
  }

  fit.label.resize(static_cast<std::size_t>(n));
  for (std::size_t g = 0; g < G; ++g) {
    Eigen::Index best = 0;
    for (Eigen::Index c = 1; c < k; ++c) {
      if (resp(static_cast<Eigen::Index>(g), c) > resp(static_cast<Eigen::Index>(g), best)) best = c;
    }
    for (int i : groups.members[g]) fit.label[static_cast<std::size_t>(i)] = static_cast<int>(best);
  }
  fit.bic = -2.0 * fit.log_likelihood + gaussian_mixture_parameter_count(k, static_cast<int>(d), options.covariance) *
                                            std::log(static_cast<double>(n));
  return fit;
}

void check(const Eigen::MatrixXd& X, const std::vector<int>& group, const GaussianMixtureOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("gaussian mixture: " + why);
  if (group.size() != static_cast<std::size_t>(X.rows())) {
    throw std::invalid_argument("gaussian mixture: " + std::to_string(group.size()) + " group ids for " +
                                std::to_string(X.rows()) + " points");
  }
}

std::uint64_t stream_seed(unsigned long long seed, int k, int start) {
  return mix(mix(mix(static_cast<std::uint64_t>(seed)) ^ static_cast<std::uint64_t>(k)) ^ static_cast<std::uint64_t>(start));
}

}  // namespace

bool GaussianMixtureOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (components < 0) return fail("components = " + std::to_string(components) + " must be >= 0");
  if (min_components < 1) return fail("min_components = " + std::to_string(min_components) + " must be >= 1");
  if (max_components < min_components) {
    return fail("max_components = " + std::to_string(max_components) + " must be >= min_components = " +
                std::to_string(min_components));
  }
  if (!(regularization > 0.0) || !std::isfinite(regularization)) {
    return fail("regularization = " + format_number(regularization) + " must be finite and > 0");
  }
  if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + " must be >= 1");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) return fail("tolerance = " + format_number(tolerance) + " must be finite and > 0");
  if (initializations < 1) return fail("initializations = " + std::to_string(initializations) + " must be >= 1");
  return true;
}

int gaussian_mixture_parameter_count(int k, int d, CovarianceType covariance) {
  const int cov = covariance == CovarianceType::Diagonal ? d : d * (d + 1) / 2;
  return (k - 1) + k * d + k * cov;
}

GaussianMixtureFit fit_gaussian_mixture(const Eigen::MatrixXd& X, const std::vector<int>& group, int k,
                                        const GaussianMixtureOptions& options, unsigned long long seed) {
  check(X, group, options);
  if (k < 1) throw std::invalid_argument("gaussian mixture: k = " + std::to_string(k) + " must be >= 1");
  const Groups groups = make_groups(group);
  if (X.rows() == 0) return GaussianMixtureFit();
  k = std::min(k, static_cast<int>(groups.members.size()));
  GaussianMixtureFit best;
  for (int start = 0; start < options.initializations; ++start) {
    GaussianMixtureFit fit = run_em(X, groups, k, options, stream_seed(seed, k, start));
    if (start == 0 || fit.log_likelihood > best.log_likelihood) best = std::move(fit);
  }
  return best;
}

GaussianMixtureFit gaussian_mixture(const Eigen::MatrixXd& X, const std::vector<int>& group,
                                    const GaussianMixtureOptions& options, unsigned long long seed, int threads) {
  check(X, group, options);
  if (X.rows() == 0) return GaussianMixtureFit();
  const int group_count = static_cast<int>(make_groups(group).members.size());
  int lo = options.components > 0 ? options.components : options.min_components;
  int hi = options.components > 0 ? options.components : options.max_components;
  hi = std::min(hi, group_count);
  lo = std::min(lo, hi);
  std::vector<GaussianMixtureFit> fits(static_cast<std::size_t>(hi - lo + 1));
  parallel_for(fits.size(), threads, [&](std::size_t i) {
    fits[i] = fit_gaussian_mixture(X, group, lo + static_cast<int>(i), options, seed);
  });
  std::size_t best = 0;
  for (std::size_t i = 1; i < fits.size(); ++i) {
    if (fits[i].bic < fits[best].bic) best = i;
  }
  return fits[best];
}

}  // namespace cohandle
