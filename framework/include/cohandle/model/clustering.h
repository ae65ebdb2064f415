#pragma once
// Clustering: every surface of the collection -> a cluster of corresponding surfaces.
#include <string>
#include <vector>

#include "cohandle/export.h"
#include <nlohmann/json_fwd.hpp>

namespace cohandle {

/// Identifies one surface of the collection.
struct SurfaceRef {
  int shape = -1;    ///< index into Collection::shapes
  int segment = -1;  ///< index into Abstraction::segments of that shape
  int surface = -1;  ///< index into SegmentAbstraction::surfaces
};

struct Clustering {
  std::vector<SurfaceRef> surfaces;  ///< all clustered surfaces
  std::vector<int> cluster;          ///< cluster id per entry of `surfaces`
  std::vector<int> seed_clusters;    ///< ids of clusters that grew from seeds (YK14 §4.2)
  int cluster_count = 0;
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const SurfaceRef& s);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, SurfaceRef& s);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Clustering& c);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Clustering& c);

}  // namespace cohandle
