#include "kmeans_clusterer.h"

#include <cohandle/cluster/check_clustering_input.h>
#include <cohandle/cluster/clustering_from_labels.h>
#include <cohandle/error.h>

namespace cohandle_kmeans {

KMeansClusterer::KMeansClusterer(const nlohmann::json& params) {
  options_.clusters = params.at("clusters").get<int>();
  options_.restarts = params.at("restarts").get<int>();
  options_.max_iterations = params.at("max_iterations").get<int>();
  options_.standardize = params.at("standardize").get<bool>();
  options_.seed = params.at("seed").get<std::int64_t>();
  // The schema's bounds already hold; this catches what a schema cannot say.
  std::string why;
  if (!options_.is_valid(&why)) throw cohandle::InputError("kmeans: " + why);
}

cohandle::Clustering KMeansClusterer::cluster(const cohandle::ClusteringInput& input,
                                              const cohandle::StageContext& context) {
  cohandle::check_clustering_input(input);
  if (input.surfaces.empty()) return cohandle::clustering_from_labels({}, {}, {});
  const KMeansResult fit =
      kmeans_groups(input.features, input.seed, input.seed_count, options_, context.seed, context.threads);
  std::vector<int> label(input.surfaces.size());
  for (std::size_t i = 0; i < label.size(); ++i) label[i] = fit.group_cluster[static_cast<std::size_t>(input.seed[i])];
  if (context.progress) context.progress(1, 1);
  return cohandle::clustering_from_labels(input.surfaces, label, input.seed);
}

cohandle::ParamSchema kmeans_schema() {
  const KMeansOptions d;
  cohandle::ParamSchema schema;
  schema.add_int("clusters", d.clusters, "number of clusters k (lowered to the number of seed clusters)", 1);
  schema.add_int("restarts", d.restarts, "k-means++ starts; the lowest energy wins", 1, 1000);
  schema.add_int("max_iterations", d.max_iterations, "Lloyd iterations per start", 1);
  schema.add_bool("standardize", d.standardize, "scale each of the 15 features to unit variance first");
  schema.add_int("seed", d.seed, "k-means++ stream, mixed with the run's seed", 0);
  return schema;
}

}  // namespace cohandle_kmeans
