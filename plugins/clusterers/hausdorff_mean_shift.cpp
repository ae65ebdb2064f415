// hausdorff-mean-shift: the free-form surface clustering of HS19 §4.1, per component (segment
// name): sub-surface clusters by Hausdorff distance under the adaptive threshold D (Eq. 1-2),
// then mean shift with the kernel of Eq. 4 over HS19's 15-D features {e1, e2, e3, n, k}.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "cohandle/cluster/clustering_from_labels.h"
#include "cohandle/cluster/hausdorff_distance.h"
#include "cohandle/cluster/hausdorff_subclusters.h"
#include "cohandle/cluster/hs19_mean_shift.h"
#include "cohandle/cluster/hs19_surface_feature.h"
#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/plugin/manifest.h"

namespace {

struct HausdorffMeanShiftOptions {
  bool align = true;             ///< map every segment abstraction's bounding box onto the unit cube before Hausdorff
  double threshold_scale = 1.0;  ///< multiplies HS19's D (Eq. 2); > 0; 1 = as printed
  int curvature_bins = 10;       ///< bins of the normalised-curvature histogram (HS19: 10); >= 3
  cohandle::Hs19MeanShiftOptions mean_shift;

  bool is_valid(std::string* why) const {
    if (!(threshold_scale > 0.0) || !std::isfinite(threshold_scale)) {
      std::ostringstream s;
      s << "threshold_scale = " << threshold_scale << " must be finite and > 0";
      if (why) *why = s.str();
      return false;
    }
    if (curvature_bins < 3) {
      if (why) *why = "curvature_bins = " + std::to_string(curvature_bins) + " must be >= 3";
      return false;
    }
    return mean_shift.is_valid(why);
  }
};

// The points a surface is compared by: its samples, else the vertices of its faces.
cohandle::MatrixX3d surface_points(const cohandle::SegmentAbstraction& seg, const cohandle::Surface& s) {
  if (s.samples.rows() > 0) return s.samples;
  std::vector<int> used;
  for (int f : s.faces) {
    for (int k = 0; k < 3; ++k) used.push_back(seg.volume.F(f, k));
  }
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  cohandle::MatrixX3d P(static_cast<Eigen::Index>(used.size()), 3);
  for (std::size_t i = 0; i < used.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = seg.volume.V.row(used[i]);
  return P;
}

// Translates and scales `P` axis by axis so that the segment's volume's bounding box becomes the
// unit cube (an axis without extent keeps scale 1), as the seed clusters align equivalent segments.
void align_to_unit_cube(const cohandle::SegmentAbstraction& seg, cohandle::MatrixX3d& P) {
  const cohandle::MatrixX3d& V = seg.volume.V.rows() > 0 ? seg.volume.V : P;
  if (V.rows() == 0) return;
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  for (int k = 0; k < 3; ++k) {
    const double extent = hi[k] - lo[k];
    P.col(k) = (P.col(k).array() - lo[k]) / (extent > 1e-12 ? extent : 1.0);
  }
}

class HausdorffMeanShift : public cohandle::Clusterer {
 public:
  explicit HausdorffMeanShift(const nlohmann::json& params) {
    options_.align = params.value("align", options_.align);
    options_.threshold_scale = params.value("threshold_scale", options_.threshold_scale);
    options_.curvature_bins = params.value("curvature_bins", options_.curvature_bins);
    const std::string kernel = params.value("kernel", std::string("exponential"));
    if (kernel == "exponential") {
      options_.mean_shift.kernel = cohandle::Hs19Kernel::Exponential;
    } else if (kernel == "gaussian") {
      options_.mean_shift.kernel = cohandle::Hs19Kernel::Gaussian;
    } else {
      throw cohandle::InputError("hausdorff-mean-shift: kernel = '" + kernel + "' must be 'exponential' or 'gaussian'");
    }
    auto& ms = options_.mean_shift;
    ms.bandwidth = params.value("bandwidth", ms.bandwidth);
    ms.neighbourhood_radius = params.value("neighbourhood_radius", ms.neighbourhood_radius);
    ms.max_iterations = params.value("max_iterations", ms.max_iterations);
    ms.tolerance = params.value("tolerance", ms.tolerance);
    ms.merge_radius = params.value("merge_radius", ms.merge_radius);
    std::string why;
    if (!options_.is_valid(&why)) throw cohandle::InputError("hausdorff-mean-shift: " + why);
  }

  cohandle::Clustering cluster(const cohandle::ClusteringInput& input, const cohandle::StageContext& context) override {
    const std::size_t n = input.surfaces.size();
    if (n == 0) return cohandle::clustering_from_labels(input.surfaces, {}, {});
    std::vector<const cohandle::SegmentAbstraction*> segment_of(n);
    std::vector<const cohandle::Surface*> surface_of(n);
    resolve(input, segment_of, surface_of);

    // Components: surfaces of the segments with one segment id (name) across the shapes.
    std::map<int, std::vector<std::size_t>> components;
    for (std::size_t i = 0; i < n; ++i) components[segment_of[i]->segment].push_back(i);

    std::vector<cohandle::MatrixX3d> points(n);
    Eigen::MatrixXd features(static_cast<Eigen::Index>(n), 15);
    cohandle::parallel_for(n, context.threads, [&](std::size_t i) {
      points[i] = surface_points(*segment_of[i], *surface_of[i]);
      if (options_.align) align_to_unit_cube(*segment_of[i], points[i]);
    });
    for (std::size_t i = 0; i < n; ++i) {
      if (points[i].rows() == 0) {
        throw cohandle::InputError("hausdorff-mean-shift: surface '" + surface_of[i]->name + "' of shape " +
                                   std::to_string(input.surfaces[i].shape) + " has neither samples nor faces");
      }
    }
    try {
      cohandle::parallel_for(n, context.threads, [&](std::size_t i) {
        features.row(static_cast<Eigen::Index>(i)) =
            cohandle::hs19_surface_feature(segment_of[i]->volume, *surface_of[i], options_.curvature_bins).transpose();
      });
    } catch (const std::invalid_argument& e) {
      // A surface with faces of no area and no samples has no principal axes.
      throw cohandle::InputError(std::string("hausdorff-mean-shift: ") + e.what());
    }

    // Cluster and sub-cluster ids unique across components; compacted at the end.
    std::vector<int> label(n), subcluster(n);
    int next_label = 0, next_subcluster = 0;
    std::size_t done = 0;
    for (const auto& component : components) {
      // A named reference, not a structured binding: C++17 lambdas cannot capture bindings.
      const std::vector<std::size_t>& members = component.second;
      const std::size_t m = members.size();
      Eigen::MatrixXd h = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
      cohandle::parallel_for(m, context.threads, [&](std::size_t a) {
        for (std::size_t b = 0; b < m; ++b) {
          if (a != b) {
            h(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) =
                cohandle::directed_hausdorff(points[members[a]], points[members[b]]);
          }
        }
      });
      const std::vector<int> sub = cohandle::hausdorff_subclusters(h, options_.threshold_scale);
      Eigen::MatrixXd X(static_cast<Eigen::Index>(m), 15);
      for (std::size_t a = 0; a < m; ++a) X.row(static_cast<Eigen::Index>(a)) = features.row(static_cast<Eigen::Index>(members[a]));
      const cohandle::MeanShiftResult r = cohandle::hs19_mean_shift(X, sub, options_.mean_shift, context.threads);
      int sub_count = 0;
      for (std::size_t a = 0; a < m; ++a) {
        label[members[a]] = next_label + r.label[a];
        subcluster[members[a]] = next_subcluster + sub[a];
        sub_count = std::max(sub_count, sub[a] + 1);
      }
      next_label += r.cluster_count;
      next_subcluster += sub_count;
      done += m;
      if (context.progress) context.progress(done, n);
    }
    return cohandle::clustering_from_labels(input.surfaces, label, subcluster);
  }

 private:
  static void resolve(const cohandle::ClusteringInput& input, std::vector<const cohandle::SegmentAbstraction*>& segment_of,
                      std::vector<const cohandle::Surface*>& surface_of) {
    if (!input.abstractions) throw cohandle::InputError("hausdorff-mean-shift: the input carries no abstractions");
    const auto& abstractions = *input.abstractions;
    for (std::size_t i = 0; i < input.surfaces.size(); ++i) {
      const cohandle::SurfaceRef& r = input.surfaces[i];
      const bool ok = r.shape >= 0 && static_cast<std::size_t>(r.shape) < abstractions.size() && r.segment >= 0 &&
                      static_cast<std::size_t>(r.segment) < abstractions[static_cast<std::size_t>(r.shape)].segments.size() &&
                      r.surface >= 0 &&
                      static_cast<std::size_t>(r.surface) < abstractions[static_cast<std::size_t>(r.shape)]
                                                                .segments[static_cast<std::size_t>(r.segment)]
                                                                .surfaces.size();
      if (!ok) {
        throw cohandle::InputError("hausdorff-mean-shift: surface reference (" + std::to_string(r.shape) + ", " +
                                   std::to_string(r.segment) + ", " + std::to_string(r.surface) +
                                   ") names no surface of the abstractions");
      }
      segment_of[i] = &abstractions[static_cast<std::size_t>(r.shape)].segments[static_cast<std::size_t>(r.segment)];
      surface_of[i] = &segment_of[i]->surfaces[static_cast<std::size_t>(r.surface)];
      for (int f : surface_of[i]->faces) {
        if (f < 0 || f >= segment_of[i]->volume.F.rows()) {
          throw cohandle::InputError("hausdorff-mean-shift: surface '" + surface_of[i]->name + "' lists face " +
                                     std::to_string(f) + " outside its volume");
        }
      }
    }
  }

  HausdorffMeanShiftOptions options_;
};

}  // namespace

COHANDLE_PLUGIN("hausdorff-mean-shift", "1.0.0", "HS19 Hausdorff sub-surface clustering then mean shift, per component") {
  HausdorffMeanShiftOptions d;
  cohandle::ParamSchema schema;
  schema.add_bool("align", d.align,
                  "map each segment abstraction's bounding box onto the unit cube before comparing surfaces, so that "
                  "corresponding surfaces of different shapes overlap");
  schema.add_double("threshold_scale", d.threshold_scale,
                    "factor on the adaptive Hausdorff threshold D of HS19 Eq. 2 (1 = as printed)", 1e-9);
  schema.add_int("curvature_bins", d.curvature_bins, "bins of the normalised Gauss curvature histogram (HS19: 10)", 3);
  schema.add_enum("kernel", "exponential", {"exponential", "gaussian"},
                  "mean-shift kernel: exp(-|d|/h) (HS19 Eq. 4) or exp(-|d|^2/h^2)");
  schema.add_double("bandwidth", d.mean_shift.bandwidth, "kernel width h (HS19: 1)", 1e-9, {}, "feature units");
  schema.add_double("neighbourhood_radius", d.mean_shift.neighbourhood_radius, "L2 radius of a point's neighbourhood N(x)",
                    1e-9, {}, "feature units");
  schema.add_int("max_iterations", d.mean_shift.max_iterations, "mean-shift steps per starting surface", 1);
  schema.add_double("tolerance", d.mean_shift.tolerance, "a start has converged when its step is shorter than this",
                    1e-15, {}, "feature units");
  schema.add_double("merge_radius", d.mean_shift.merge_radius, "converged points closer than this are one cluster",
                    1e-9, {}, "feature units");
  registrar.add<HausdorffMeanShift>("hausdorff-mean-shift",
                                    "per component: sub-surface clusters by Hausdorff distance under HS19's adaptive "
                                    "threshold, then mean shift over HS19's 15-D features (HS19 §4.1)",
                                    schema);
}
