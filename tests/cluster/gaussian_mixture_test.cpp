#include "cohandle/cluster/gaussian_mixture.h"

#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "cluster/blobs.h"

namespace cohandle {
namespace {

Eigen::MatrixXd three_centres() {
  Eigen::MatrixXd c(3, 4);
  c << 0.0, 0.0, 0.0, 0.0,  //
      1.0, 0.0, 0.5, 0.0,   //
      0.0, 1.0, 0.0, 1.0;
  return c;
}

TEST(GaussianMixture, recovers_three_separated_components) {
  const Eigen::MatrixXd X = test::gaussian_blobs(three_centres(), 30, 0.05);
  for (CovarianceType type : {CovarianceType::Diagonal, CovarianceType::Full}) {
    GaussianMixtureOptions o;
    o.covariance = type;
    const GaussianMixtureFit fit = fit_gaussian_mixture(X, test::singleton_groups(X.rows()), 3, o, 1);
    EXPECT_TRUE(test::matches_blobs(fit.label, 30));
    EXPECT_NEAR(fit.weights.sum(), 1.0, 1e-12);
    EXPECT_TRUE(std::isfinite(fit.log_likelihood));
    EXPECT_TRUE(fit.converged);
  }
}

TEST(GaussianMixture, bic_picks_three_among_one_to_six) {
  const Eigen::MatrixXd X = test::gaussian_blobs(three_centres(), 30, 0.05, 3);
  GaussianMixtureOptions o;
  o.min_components = 1;
  o.max_components = 6;
  const GaussianMixtureFit fit = gaussian_mixture(X, test::singleton_groups(X.rows()), o, 5, 2);
  EXPECT_EQ(fit.components, 3);
  EXPECT_TRUE(test::matches_blobs(fit.label, 30));
}

TEST(GaussianMixture, must_link_groups_share_a_component) {
  const Eigen::MatrixXd X = test::gaussian_blobs(three_centres(), 30, 0.05);
  std::vector<int> group = test::singleton_groups(X.rows());
  group[40] = group[2];
  group[75] = group[2];
  GaussianMixtureOptions o;
  o.components = 3;
  const GaussianMixtureFit fit = gaussian_mixture(X, group, o, 9, 1);
  EXPECT_EQ(fit.label[40], fit.label[2]);
  EXPECT_EQ(fit.label[75], fit.label[2]);
}

TEST(GaussianMixture, same_result_for_any_thread_count) {
  const Eigen::MatrixXd X = test::gaussian_blobs(three_centres(), 20, 0.2, 13);
  const auto g = test::singleton_groups(X.rows());
  GaussianMixtureOptions o;
  o.max_components = 5;
  const GaussianMixtureFit a = gaussian_mixture(X, g, o, 21, 1);
  const GaussianMixtureFit b = gaussian_mixture(X, g, o, 21, 3);
  EXPECT_EQ(a.components, b.components);
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.log_likelihood, b.log_likelihood);
}

TEST(GaussianMixture, degenerate_input_gives_finite_fit) {
  const Eigen::MatrixXd same = Eigen::MatrixXd::Constant(8, 15, -0.2);
  const GaussianMixtureFit fit = gaussian_mixture(same, test::singleton_groups(8), GaussianMixtureOptions(), 0, 1);
  EXPECT_TRUE(std::isfinite(fit.log_likelihood));
  EXPECT_TRUE(fit.means.allFinite());
  EXPECT_EQ(std::set<int>(fit.label.begin(), fit.label.end()).size(), 1u);
  const GaussianMixtureFit one = gaussian_mixture(Eigen::MatrixXd::Zero(1, 15), {0}, GaussianMixtureOptions(), 0, 1);
  EXPECT_EQ(one.components, 1);
  EXPECT_EQ(one.label, std::vector<int>{0});
  EXPECT_EQ(gaussian_mixture(Eigen::MatrixXd(0, 15), {}, GaussianMixtureOptions(), 0, 1).components, 0);
}

TEST(GaussianMixture, parameter_count_and_options) {
  EXPECT_EQ(gaussian_mixture_parameter_count(3, 2, CovarianceType::Diagonal), 2 + 6 + 6);
  EXPECT_EQ(gaussian_mixture_parameter_count(3, 2, CovarianceType::Full), 2 + 6 + 9);
  GaussianMixtureOptions o;
  o.min_components = 4;
  o.max_components = 2;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("max_components"), std::string::npos);
  EXPECT_THROW(gaussian_mixture(Eigen::MatrixXd::Zero(2, 2), {0, 1}, o, 0, 1), std::invalid_argument);
  EXPECT_THROW(fit_gaussian_mixture(Eigen::MatrixXd::Zero(2, 2), {0, 1}, 0, GaussianMixtureOptions(), 0),
               std::invalid_argument);
}

}  // namespace
}  // namespace cohandle
