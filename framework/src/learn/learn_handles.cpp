// The learn stage: YK14 §4.3-4.4 from clustered abstraction surfaces to a HandleModel.
#include "cohandle/learn/learn_handles.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/learn/anchors.h"
#include "cohandle/learn/conditionals.h"
#include "cohandle/learn/contact_graph.h"
#include "cohandle/learn/dof_statistics.h"
#include "cohandle/learn/refit_surface.h"
#include "cohandle/learn/surface_families.h"

namespace cohandle {
namespace {

std::string ref_text(const SurfaceRef& r) {
  return "(shape " + std::to_string(r.shape) + ", segment " + std::to_string(r.segment) + ", surface " +
         std::to_string(r.surface) + ")";
}

void check_input(const Collection& collection, const Segmentation& segmentation,
                 const std::vector<Abstraction>& abstractions, const Clustering& clustering) {
  if (abstractions.size() != collection.shapes.size()) {
    throw InputError("learn: " + std::to_string(abstractions.size()) + " abstractions for " +
                     std::to_string(collection.shapes.size()) + " shapes; the abstract stage must give one per shape");
  }
  if (clustering.cluster.size() != clustering.surfaces.size()) {
    throw InputError("learn: the clustering has " + std::to_string(clustering.surfaces.size()) + " surfaces but " +
                     std::to_string(clustering.cluster.size()) + " cluster ids");
  }
  for (std::size_t m = 0; m < abstractions.size(); ++m) {
    for (const SegmentAbstraction& seg : abstractions[m].segments) {
      if (!segmentation.segment_names.empty() &&
          (seg.segment < 0 || seg.segment >= static_cast<int>(segmentation.segment_names.size()))) {
        throw InputError("learn: shape '" + abstractions[m].shape_id + "' has an abstraction of segment " +
                         std::to_string(seg.segment) + ", which the segmentation does not name");
      }
      for (const Surface& s : seg.surfaces) {
        if (!s.samples.allFinite() || !s.centroid.allFinite() || !s.normal.allFinite() || !std::isfinite(s.area)) {
          throw InputError("learn: surface '" + s.name + "' of shape '" + abstractions[m].shape_id +
                           "' has non-finite samples, centroid, normal or area");
        }
        for (int f : s.faces) {
          if (f < 0 || f >= seg.volume.F.rows()) {
            throw InputError("learn: surface '" + s.name + "' of shape '" + abstractions[m].shape_id + "' names face " +
                             std::to_string(f) + " of a volume with " + std::to_string(seg.volume.F.rows()) + " faces");
          }
        }
      }
    }
  }
  std::set<std::tuple<int, int, int>> seen;
  for (std::size_t i = 0; i < clustering.surfaces.size(); ++i) {
    const SurfaceRef& r = clustering.surfaces[i];
    const bool in_range = r.shape >= 0 && r.shape < static_cast<int>(abstractions.size()) && r.segment >= 0 &&
                          r.segment < static_cast<int>(abstractions[r.shape].segments.size()) && r.surface >= 0 &&
                          r.surface < static_cast<int>(abstractions[r.shape].segments[r.segment].surfaces.size());
    if (!in_range) throw InputError("learn: the clustering refers to a surface that does not exist " + ref_text(r));
    if (!seen.insert({r.shape, r.segment, r.surface}).second) {
      throw InputError("learn: the clustering lists surface " + ref_text(r) + " twice");
    }
    const int c = clustering.cluster[i];
    if (c < 0 || c >= clustering.cluster_count) {
      throw InputError("learn: cluster id " + std::to_string(c) + " of surface " + ref_text(r) + " is outside [0, " +
                       std::to_string(clustering.cluster_count) + ")");
    }
  }
}

// The most frequent name, ties to the alphabetically first.
std::string common_name(const std::vector<const Surface*>& surfaces) {
  std::map<std::string, int> count;
  for (const Surface* s : surfaces) ++count[s->name];
  std::string best;
  int most = 0;
  for (const auto& [name, n] : count) {
    if (n > most) {
      most = n;
      best = name;
    }
  }
  return best;
}

// Several clusters can share their surfaces' most frequent name (the clusterer split one part's
// surface into two groups of models). Each handle must be addressable on its own (a task, the
// editor), so the one with most instances keeps the name and the k-th (k >= 2) is "<name>#k".
void make_names_unique(std::vector<Handle>& handles) {
  std::map<std::string, std::vector<std::size_t>> by_name;
  for (std::size_t h = 0; h < handles.size(); ++h) by_name[handles[h].name].push_back(h);
  std::set<std::string> taken;
  for (const Handle& h : handles) taken.insert(h.name);
  for (auto& [name, group] : by_name) {
    if (group.size() < 2) continue;
    std::stable_sort(group.begin(), group.end(), [&](std::size_t a, std::size_t b) {
      return handles[a].instances.size() > handles[b].instances.size();
    });
    int k = 2;
    for (std::size_t i = 1; i < group.size(); ++i) {
      std::string unique;
      do unique = numbered_handle_name(name, k++);
      while (taken.count(unique) != 0);
      taken.insert(unique);
      handles[group[i]].name = unique;
    }
  }
}

bool all_finite(const HandleModel& m) {
  const auto finite = [](double v) { return std::isfinite(v); };
  for (const Handle& h : m.handles) {
    if (!finite(h.p_plane) || !finite(h.p_sphere) || !finite(h.p_cylinder) || !h.centroid.allFinite() ||
        !h.normal.allFinite()) {
      return false;
    }
    for (const DofStatistics& d : h.dofs) {
      for (double v : {d.mean, d.std, d.min, d.max, d.range_min, d.range_max, d.threshold}) {
        if (!finite(v)) return false;
      }
    }
    for (const HandleInstance& inst : h.instances) {
      for (const auto& [dof, v] : inst.values) {
        if (!finite(v)) return false;
      }
    }
  }
  for (const Conditional& c : m.conditionals) {
    for (double v : {c.mean_dependent, c.mean_source, c.slope, c.residual_std, c.correlation}) {
      if (!finite(v)) return false;
    }
  }
  return true;
}

}  // namespace

LearnResult learn_handle_model(const Collection& collection, const Segmentation& segmentation,
                               const std::vector<Abstraction>& abstractions, const Clustering& clustering,
                               const LearnOptions& options, int threads) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError("stages.learn: " + why, {}, "stages.learn.params");
  check_input(collection, segmentation, abstractions, clustering);

  LearnResult result;
  result.co_constrained = abstractions;
  result.model.category = collection.category;

  std::vector<std::vector<SurfaceRef>> members(static_cast<std::size_t>(clustering.cluster_count));
  for (std::size_t i = 0; i < clustering.surfaces.size(); ++i) {
    members[static_cast<std::size_t>(clustering.cluster[i])].push_back(clustering.surfaces[i]);
  }
  for (auto& list : members) {
    std::sort(list.begin(), list.end(), [](const SurfaceRef& a, const SurfaceRef& b) {
      return std::tie(a.shape, a.segment, a.surface) < std::tie(b.shape, b.segment, b.surface);
    });
  }
  std::vector<std::size_t> clusters;  // non-empty cluster ids, in order: handle h is clusters[h]
  for (std::size_t c = 0; c < members.size(); ++c) {
    if (!members[c].empty()) clusters.push_back(c);
  }

  // YK14 §4.3: family per cluster, then every surface refit on the original points. Each cluster
  // writes only its own handle and its own surfaces (a surface is in one cluster).
  const bool printed = options.planarity == "printed";
  // Length DOFs in the statistics frame (LearnOptions::statistics_frame).
  result.model.shape_scale.assign(collection.shapes.size(), 1.0);
  if (options.statistics_frame == "collection" && !collection.shapes.empty()) {
    double mean_scale = 0.0;
    for (const Shape& shape : collection.shapes) mean_scale += shape.frame.scale;
    mean_scale /= static_cast<double>(collection.shapes.size());
    if (mean_scale > 0 && std::isfinite(mean_scale)) {
      for (std::size_t i = 0; i < collection.shapes.size(); ++i) {
        result.model.shape_scale[i] = collection.shapes[i].frame.scale / mean_scale;
      }
    }
  }
  // Per shape, what ty is measured from (LearnOptions::translation_origin).
  std::vector<double> floor_height(collection.shapes.size(), 0.0);
  if (options.translation_origin == "floor") {
    for (std::size_t i = 0; i < collection.shapes.size(); ++i) {
      const MatrixX3d& V = collection.shapes[i].mesh.V;
      if (V.rows() > 0) floor_height[i] = V.col(1).minCoeff();
    }
  }
  result.model.shape_floor = floor_height;
  std::vector<Handle> handles(clusters.size());
  std::vector<int> failed_refits(clusters.size(), 0);
  parallel_for(clusters.size(), threads, [&](std::size_t h) {
    const std::vector<SurfaceRef>& refs = members[clusters[h]];
    std::vector<const Surface*> surfaces;
    for (const SurfaceRef& r : refs) surfaces.push_back(&abstractions[r.shape].segments[r.segment].surfaces[r.surface]);
    const ClusterFamily family = cluster_family(surfaces, options.family_threshold, printed);
    Handle& handle = handles[h];
    handle.cluster = static_cast<int>(clusters[h]);
    handle.name = common_name(surfaces);
    handle.family = family.family;
    handle.p_plane = family.p_plane;
    handle.p_sphere = family.p_sphere;
    handle.p_cylinder = family.p_cylinder;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    std::vector<double> isotropy;
    for (const SurfaceRef& r : refs) {
      Surface& out = result.co_constrained[r.shape].segments[r.segment].surfaces[r.surface];
      bool ok = false;
      out = refit_surface(out, collection.shapes[r.shape].mesh, family.family, options.cubic_gain, &ok);
      if (!ok) ++failed_refits[h];
      HandleInstance inst;
      inst.shape = r.shape;
      inst.shape_id = abstractions[r.shape].shape_id;
      inst.segment = r.segment;
      inst.surface = r.surface;
      const Mesh& volume = result.co_constrained[r.shape].segments[r.segment].volume;
      inst.values = surface_dof_values(out, &volume);
      if (inst.values.count(Dof::Ty)) inst.values[Dof::Ty] -= floor_height[r.shape];
      for (auto& [dof, v] : inst.values) {
        if (dof != Dof::Rx && dof != Dof::Ry && dof != Dof::Rz) v *= result.model.shape_scale[r.shape];
      }
      isotropy.push_back(in_plane_isotropy(out, &volume));
      handle.centroid += Eigen::Vector3d(inst.values[Dof::Tx], inst.values[Dof::Ty], inst.values[Dof::Tz]);
      normal += out.normal;
      handle.instances.push_back(std::move(inst));
    }
    handle.centroid /= static_cast<double>(refs.size());
    std::nth_element(isotropy.begin(), isotropy.begin() + isotropy.size() / 2, isotropy.end());
    if (isotropy[isotropy.size() / 2] >= kRoundHandleIsotropy) {
      for (HandleInstance& inst : handle.instances) {
        for (Dof d : {Dof::Rx, Dof::Ry, Dof::Rz}) inst.values.erase(d);
      }
    }
    if (normal.norm() > 1e-12) handle.normal = normal.normalized();
    compute_handle_dofs(handle, options);
  });

  make_names_unique(handles);
  const std::vector<int> pairs = symmetric_handle_pairs(result.co_constrained, segmentation, handles);
  for (std::size_t h = 0; h < handles.size(); ++h) handles[h].symmetric_pair = pairs[h];
  result.model.conditionals = learn_conditionals(handles, options, threads, &result.co_constrained);
  const RelationForest forest = relation_forest(result.model.conditionals, relation_forest_options(options, handles));
  result.model.significant = forest.significant;
  result.model.identities = forest.identities;
  result.model.contacts = contact_graph(result.co_constrained, handles, options.contact_distance, threads);
  result.model.anchors = choose_anchors(handles);
  result.model.handles = std::move(handles);

  // The fallbacks taken, so that a thin collection explains its thin model.
  if (collection.shapes.size() < 2) {
    result.notes.push_back("the collection has " + std::to_string(collection.shapes.size()) +
                           " model(s): statistics come from it alone (a handle with one instance has zero variance and is "
                           "fixed) and no conditionals are learned");
  }
  int singles = 0, failed = 0;
  for (std::size_t h = 0; h < clusters.size(); ++h) {
    if (members[clusters[h]].size() == 1) ++singles;
    failed += failed_refits[h];
  }
  if (singles > 0 && collection.shapes.size() >= 2) {
    result.notes.push_back(std::to_string(singles) +
                           " cluster(s) have a single surface: their DOFs have zero variance and are fixed");
  }
  if (failed > 0) {
    result.notes.push_back(std::to_string(failed) +
                           " surface(s) could not be refit (too few points or degenerate): kept as abstracted");
  }
  std::map<int, std::set<int>> models_of_segment;
  int degenerate = 0;
  for (std::size_t m = 0; m < abstractions.size(); ++m) {
    for (const SegmentAbstraction& seg : abstractions[m].segments) {
      models_of_segment[seg.segment].insert(static_cast<int>(m));
      for (const Surface& s : seg.surfaces) {
        if (!(s.area > 0) || s.samples.rows() < 3) ++degenerate;
      }
    }
  }
  if (collection.shapes.size() >= 2) {
    for (const auto& [segment, models] : models_of_segment) {
      if (models.size() != 1) continue;
      const std::string name = segment >= 0 && segment < static_cast<int>(segmentation.segment_names.size())
                                   ? segmentation.segment_names[segment]
                                   : std::to_string(segment);
      result.notes.push_back("segment '" + name + "' occurs in one model only: its handles are fixed");
    }
  }
  if (degenerate > 0) {
    result.notes.push_back(std::to_string(degenerate) +
                           " surface(s) have zero area or fewer than 3 samples: no family score and no rotation DOFs");
  }
  if (!all_finite(result.model)) {
    throw NumericalError("learn: a statistic came out non-finite; this is a bug, please report the input");
  }
  return result;
}

}  // namespace cohandle
