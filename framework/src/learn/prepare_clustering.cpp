#include "cohandle/learn/seed_clusters.h"

#include "cohandle/error.h"

namespace cohandle {

ClusteringInput prepare_clustering(const Collection& collection, const Segmentation& segmentation,
                                   const std::vector<Abstraction>& abstractions, const SeedOptions& options,
                                   int threads) {
  if (abstractions.size() != collection.shapes.size()) {
    throw InputError("prepare_clustering: " + std::to_string(abstractions.size()) + " abstractions for " +
                     std::to_string(collection.shapes.size()) + " shapes");
  }
  ClusteringInput input;
  input.collection = &collection;
  input.segmentation = &segmentation;
  input.abstractions = &abstractions;
  input.surfaces = list_surfaces(abstractions);
  input.seed = seed_clusters(abstractions, input.surfaces, options, threads, &input.seed_count);
  input.features = surface_features(abstractions, input.surfaces, input.seed, input.seed_count, options, threads);
  return input;
}

}  // namespace cohandle
