#pragma once
// The learn stage (YK14 §4.3-4.4): co-constrained abstraction, degrees of freedom, conditional
// statistics, contact graph and anchors, from the clustered surfaces of a collection.
#include <string>
#include <vector>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/clustering.h"
#include "cohandle/model/collection.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/params/param_schema.h"

namespace cohandle {

/// The pipeline keys of `stages.learn` are these field names.
struct LearnOptions {
  double translation_std = 0.05;   ///< t fixed below this std, in units of the unit-diagonal box; > 0
  double rotation_std_deg = 10.0;  ///< θ fixed below this std, degrees; > 0
  double scale_std = 0.05;         ///< s fixed below this std, as a fraction of the largest span; > 0
  double family_threshold = 0.9;   ///< a cluster takes a family when its probability exceeds this; (0, 1]
  double range_sigmas = 3.0;       ///< half-width of a ranged DOF's admissible range, in std; > 0
  bool is_valid(std::string* why) const;
};

/// The schema of LearnOptions, for pipeline validation and `plugins inspect`-style listings.
COHANDLE_EXPORT ParamSchema learn_options_schema();
/// LearnOptions from validated parameters (every key present).
COHANDLE_EXPORT LearnOptions learn_options_from_json(const nlohmann::json& params);

struct LearnResult {
  HandleModel model;
  std::vector<Abstraction> co_constrained;  ///< the abstractions with categorised surfaces refit (YK14 §4.3)
};

/// Learns the handle model. `abstractions` has one entry per shape of `collection`; `clustering`
/// covers their surfaces. Degenerate input (one model, a cluster of one surface, zero variance)
/// gives documented fallbacks, never NaN. Throws InputError for inconsistent input.
COHANDLE_EXPORT LearnResult learn_handle_model(const Collection& collection, const Segmentation& segmentation,
                                               const std::vector<Abstraction>& abstractions,
                                               const Clustering& clustering, const LearnOptions& options,
                                               int threads);

}  // namespace cohandle
