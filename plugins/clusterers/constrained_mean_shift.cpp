// constrained-mean-shift: the global clustering of YK14 §4.2 (Eq. 2) over the host's 15-D
// surface features, with neighbourhoods grown to whole seed clusters.
#include "cohandle/cluster/check_clustering_input.h"
#include "cohandle/cluster/clustering_from_labels.h"
#include "cohandle/cluster/constrained_mean_shift.h"
#include "cohandle/error.h"
#include "cohandle/plugin/manifest.h"

namespace {

class ConstrainedMeanShift : public cohandle::Clusterer {
 public:
  explicit ConstrainedMeanShift(const nlohmann::json& params) {
    options_.bandwidth = params.value("bandwidth", options_.bandwidth);
    options_.neighbourhood_radius = params.value("neighbourhood_radius", options_.neighbourhood_radius);
    options_.max_iterations = params.value("max_iterations", options_.max_iterations);
    options_.tolerance = params.value("tolerance", options_.tolerance);
    options_.merge_radius = params.value("merge_radius", options_.merge_radius);
    options_.basins = params.value("basins", options_.basins);
    options_.starts_per_group = params.value("starts_per_group", options_.starts_per_group);
    std::string why;
    if (!options_.is_valid(&why)) throw cohandle::InputError("constrained-mean-shift: " + why);
  }

  cohandle::Clustering cluster(const cohandle::ClusteringInput& input, const cohandle::StageContext& context) override {
    cohandle::check_clustering_input(input);
    const cohandle::MeanShiftResult r =
        cohandle::constrained_mean_shift(input.features, input.seed, options_, context.threads);
    if (context.progress) context.progress(1, 1);
    return cohandle::clustering_from_labels(input.surfaces, r.label, input.seed);
  }

 private:
  cohandle::MeanShiftOptions options_;
};

}  // namespace

COHANDLE_PLUGIN("constrained-mean-shift", "1.0.0", "YK14 constrained mean-shift clustering of surfaces") {
  cohandle::MeanShiftOptions d;
  cohandle::ParamSchema schema;
  schema.add_double("bandwidth", d.bandwidth, "Gaussian kernel width h (c = 1 / (2 h^2)) in feature units", 1e-9, {},
                    "feature units");
  schema.add_double("neighbourhood_radius", d.neighbourhood_radius,
                    "L2 radius of a point's neighbourhood N(x); 0 means 2.5 * bandwidth", 0.0, {}, "feature units");
  schema.add_int("max_iterations", d.max_iterations, "mean-shift steps per starting surface", 1);
  schema.add_double("tolerance", d.tolerance, "a start has converged when its step is shorter than this", 1e-15, {},
                    "feature units");
  schema.add_double("merge_radius", d.merge_radius,
                    "converged points closer than this are one mode; 0 means bandwidth / 2", 0.0, {}, "feature units");
  schema.add_bool("basins", d.basins,
                  "stop a shift once it enters a certified contraction ball around its seed's first end point "
                  "(end points within (0.9 tolerance + |m(e) - e|) / 0.1 of the full shift's); false shifts every "
                  "start to convergence");
  schema.add_int("starts_per_group", d.starts_per_group,
                 "at most this many members of each seed start a shift (farthest-point sampling in feature space; "
                 "the others end where their nearest start ended); 0: every surface starts, as YK14 (the same "
                 "when no seed is larger)",
                 0);
  registrar.add<ConstrainedMeanShift>("constrained-mean-shift",
                                      "mean shift with a Gaussian kernel whose neighbourhoods include whole seed "
                                      "clusters (YK14 Eq. 2); seeds stay together",
                                      schema);
}
