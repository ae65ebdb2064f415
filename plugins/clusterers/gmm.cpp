// gmm: the semi-supervised Gaussian mixture YK14 §4.2 compares its mean shift with; seed
// clusters are must-link groups, the model order is given or chosen by BIC.
#include "cohandle/cluster/check_clustering_input.h"
#include "cohandle/cluster/clustering_from_labels.h"
#include "cohandle/cluster/gaussian_mixture.h"
#include "cohandle/error.h"
#include "cohandle/plugin/manifest.h"

namespace {

class Gmm : public cohandle::Clusterer {
 public:
  explicit Gmm(const nlohmann::json& params) {
    options_.components = params.value("components", options_.components);
    options_.min_components = params.value("min_components", options_.min_components);
    options_.max_components = params.value("max_components", options_.max_components);
    const std::string covariance = params.value("covariance", std::string("diagonal"));
    if (covariance == "diagonal") {
      options_.covariance = cohandle::CovarianceType::Diagonal;
    } else if (covariance == "full") {
      options_.covariance = cohandle::CovarianceType::Full;
    } else {
      throw cohandle::InputError("gmm: covariance = '" + covariance + "' must be 'diagonal' or 'full'");
    }
    options_.regularization = params.value("regularization", options_.regularization);
    options_.max_iterations = params.value("max_iterations", options_.max_iterations);
    options_.tolerance = params.value("tolerance", options_.tolerance);
    options_.initializations = params.value("initializations", options_.initializations);
    std::string why;
    if (!options_.is_valid(&why)) throw cohandle::InputError("gmm: " + why);
  }

  cohandle::Clustering cluster(const cohandle::ClusteringInput& input, const cohandle::StageContext& context) override {
    cohandle::check_clustering_input(input);
    const cohandle::GaussianMixtureFit fit =
        cohandle::gaussian_mixture(input.features, input.seed, options_, context.seed, context.threads);
    if (context.progress) context.progress(1, 1);
    if (input.surfaces.empty()) return cohandle::clustering_from_labels(input.surfaces, {}, {});
    return cohandle::clustering_from_labels(input.surfaces, fit.label, input.seed);
  }

 private:
  cohandle::GaussianMixtureOptions options_;
};

}  // namespace

COHANDLE_PLUGIN("gmm", "1.0.0", "Semi-supervised Gaussian mixture clustering of surfaces") {
  cohandle::GaussianMixtureOptions d;
  cohandle::ParamSchema schema;
  schema.add_int("components", d.components, "number of clusters; 0 chooses it by BIC", 0);
  schema.add_int("min_components", d.min_components, "smallest number of clusters BIC tries", 1);
  schema.add_int("max_components", d.max_components, "largest number of clusters BIC tries", 1);
  schema.add_enum("covariance", "diagonal", {"diagonal", "full"}, "covariance model of each component");
  schema.add_double("regularization", d.regularization, "added to every covariance's diagonal", 1e-12, {},
                    "feature units^2");
  schema.add_int("max_iterations", d.max_iterations, "EM iterations per start", 1);
  schema.add_double("tolerance", d.tolerance, "EM stops when the log-likelihood gains less than this per surface",
                    1e-15);
  schema.add_int("initializations", d.initializations, "k-means++ starts per model order; the most likely is kept", 1);
  registrar.add<Gmm>("gmm",
                     "EM on the 15-D surface features with seed clusters as must-link groups; model order given "
                     "or chosen by BIC",
                     schema);
}
