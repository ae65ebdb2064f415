#pragma once
// KMeansClusterer: the cohandle cluster stage "kmeans", k-means on the YK14 surface features with
// the seed clusters as groups that are never split.
#include <nlohmann/json.hpp>

#include <cohandle/params/param_schema.h>
#include <cohandle/stages/clusterer.h>

#include "kmeans.h"

namespace cohandle_kmeans {

class KMeansClusterer : public cohandle::Clusterer {
 public:
  /// `params` holds every key of kmeans_schema() (the host validated them and filled in the
  /// defaults). Throws cohandle::InputError when they do not make valid KMeansOptions.
  explicit KMeansClusterer(const nlohmann::json& params);

  /// Clusters input.surfaces by their features (input.features, #surfaces x 15) into at most
  /// `clusters` clusters, each seed cluster (input.seed) inside one cluster. The result lists
  /// input.surfaces in their order; it depends on context.seed and the options, not on
  /// context.threads. Throws cohandle::InputError when the input is inconsistent
  /// (cohandle::check_clustering_input).
  cohandle::Clustering cluster(const cohandle::ClusteringInput& input, const cohandle::StageContext& context) override;

  const KMeansOptions& options() const { return options_; }

 private:
  KMeansOptions options_;
};

/// The parameters of the kmeans stage, with KMeansOptions' defaults.
cohandle::ParamSchema kmeans_schema();

}  // namespace cohandle_kmeans
