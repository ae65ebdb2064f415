#include "cohandle/cluster/check_clustering_input.h"

#include <string>

#include "cohandle/error.h"

namespace cohandle {

void check_clustering_input(const ClusteringInput& input) {
  const auto n = static_cast<Eigen::Index>(input.surfaces.size());
  if (input.features.rows() != n || input.features.cols() != 15) {
    throw InputError("clustering input: features are " + std::to_string(input.features.rows()) + " x " +
                     std::to_string(input.features.cols()) + ", expected " + std::to_string(n) + " x 15");
  }
  if (!input.features.allFinite()) throw InputError("clustering input: features contain NaN or infinite values");
  if (input.seed.size() != input.surfaces.size()) {
    throw InputError("clustering input: " + std::to_string(input.seed.size()) + " seed ids for " + std::to_string(n) +
                     " surfaces");
  }
  for (std::size_t i = 0; i < input.seed.size(); ++i) {
    if (input.seed[i] < 0 || input.seed[i] >= input.seed_count) {
      throw InputError("clustering input: seed id " + std::to_string(input.seed[i]) + " of surface " + std::to_string(i) +
                       " is outside [0, " + std::to_string(input.seed_count) + ")");
    }
  }
}

}  // namespace cohandle
