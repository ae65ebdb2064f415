#pragma once
// Clusterer: every surface of the collection -> clusters of corresponding surfaces
// (YK14 §4.2 global clustering; HS19 §4.1).
#include <vector>

#include <Eigen/Core>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/clustering.h"
#include "cohandle/model/collection.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/stages/stage.h"

namespace cohandle {

/// What the host prepares for a clusterer: the surfaces of all abstractions, the YK14 seed
/// clusters (Eq. 1) and the YK14 15-D feature vectors (§4.2). A clusterer that works from its
/// own features (HS19) reads the abstractions and meshes through the pointers.
struct ClusteringInput {
  const Collection* collection = nullptr;
  const Segmentation* segmentation = nullptr;
  const std::vector<Abstraction>* abstractions = nullptr;  ///< one per shape, collection order
  std::vector<SurfaceRef> surfaces;  ///< every surface, in (shape, segment, surface) order
  Eigen::MatrixXd features;          ///< #surfaces x 15: e1 e2 e3 n κ1 κ2 κ3 (YK14 §4.2)
  std::vector<int> seed;             ///< #surfaces seed cluster id, in [0, seed_count)
  int seed_count = 0;
};

class COHANDLE_EXPORT Clusterer : public Stage {
 public:
  ~Clusterer() override;
  StageKind kind() const final { return StageKind::Cluster; }

  /// Returns a Clustering whose `surfaces` equal input.surfaces (same order), with a cluster id
  /// in [0, cluster_count) per surface. Deterministic for a given context.seed whatever
  /// context.threads is.
  virtual Clustering cluster(const ClusteringInput& input, const StageContext& context) = 0;
};

}  // namespace cohandle
