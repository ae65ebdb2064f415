// YK14 §4.4 Eq. 3: conditional Gaussians among handle DOFs.
#include "cohandle/learn/conditionals.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/geometry/segment_pieces.h"
#include "../core/disjoint_sets.h"

namespace cohandle {
namespace {

// A handle's DOF values in one model (several instances of the handle in a model are averaged).
struct ModelValues {
  int shape = -1;
  int segment = -1;  ///< the segment of the handle's instances in this model, -2 when they differ
  int piece = -1;    ///< the volume piece of those instances (piece_of), -2 when they differ, -1 unknown
  std::array<double, kDofCount> value{};
  std::array<bool, kDofCount> defined{};
};

// Per face of `volume`, its connected piece (segment_pieces: faces sharing a vertex index or a
// vertex position, so that a volume written with split vertices stays one piece); the numbers
// only tell the pieces apart.
std::vector<int> volume_pieces(const Mesh& volume) {
  std::vector<int> all(static_cast<std::size_t>(volume.F.rows()));
  std::iota(all.begin(), all.end(), 0);
  std::vector<int> out(all.size(), 0);
  if (all.empty()) return out;
  // Every piece with area is its own (as the fem deformer meshes them); none without area exists
  // in a closed volume.
  const std::vector<std::vector<int>> pieces = segment_pieces(volume.V, volume.F, all, 1e-9);
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    for (int f : pieces[p]) out[static_cast<std::size_t>(f)] = static_cast<int>(p);
  }
  return out;
}

// The volume piece of an instance's surface (the piece of its first face), -1 without faces or
// abstractions. `pieces` caches volume_pieces per (shape, segment).
int piece_of(const HandleInstance& inst, const std::vector<Abstraction>* abstractions,
             std::map<std::pair<int, int>, std::vector<int>>& pieces) {
  if (abstractions == nullptr) return -1;
  const bool known = inst.shape >= 0 && static_cast<std::size_t>(inst.shape) < abstractions->size() &&
                     inst.segment >= 0 &&
                     static_cast<std::size_t>(inst.segment) < (*abstractions)[static_cast<std::size_t>(inst.shape)].segments.size() &&
                     inst.surface >= 0 &&
                     static_cast<std::size_t>(inst.surface) <
                         (*abstractions)[static_cast<std::size_t>(inst.shape)].segments[static_cast<std::size_t>(inst.segment)].surfaces.size();
  if (!known) {
    throw InputError("conditionals: a handle instance refers to surface " + std::to_string(inst.surface) + " of segment " +
                     std::to_string(inst.segment) + " of shape " + std::to_string(inst.shape) +
                     ", which the abstractions do not have");
  }
  const SegmentAbstraction& seg = (*abstractions)[static_cast<std::size_t>(inst.shape)].segments[static_cast<std::size_t>(inst.segment)];
  const Surface& surface = seg.surfaces[static_cast<std::size_t>(inst.surface)];
  if (surface.faces.empty()) return -1;
  auto it = pieces.find({inst.shape, inst.segment});
  if (it == pieces.end()) it = pieces.emplace(std::make_pair(inst.shape, inst.segment), volume_pieces(seg.volume)).first;
  const int f = surface.faces.front();
  return f >= 0 && static_cast<std::size_t>(f) < it->second.size() ? it->second[static_cast<std::size_t>(f)] : -1;
}

std::vector<ModelValues> per_model_values(const Handle& handle, const std::vector<Abstraction>* abstractions) {
  std::map<std::pair<int, int>, std::vector<int>> pieces;
  std::vector<ModelValues> out;
  std::vector<std::array<int, kDofCount>> counts;
  std::vector<HandleInstance> instances = handle.instances;
  std::stable_sort(instances.begin(), instances.end(),
                   [](const HandleInstance& a, const HandleInstance& b) { return a.shape < b.shape; });
  for (const HandleInstance& inst : instances) {
    if (out.empty() || out.back().shape != inst.shape) {
      out.push_back({});
      out.back().shape = inst.shape;
      out.back().segment = inst.segment;
      out.back().piece = piece_of(inst, abstractions, pieces);
      counts.push_back({});
    } else if (out.back().piece != piece_of(inst, abstractions, pieces)) {
      out.back().piece = -2;
    }
    if (out.back().segment != inst.segment) out.back().segment = -2;
    for (const auto& [dof, v] : inst.values) {
      const int k = static_cast<int>(dof);
      out.back().value[k] += v;
      out.back().defined[k] = true;
      ++counts.back()[k];
    }
  }
  for (std::size_t m = 0; m < out.size(); ++m) {
    for (int k = 0; k < kDofCount; ++k) {
      if (counts[m][k] > 0) out[m].value[k] /= counts[m][k];
    }
  }
  return out;
}

double strength_key(const Conditional& c) { return 1.0 - c.correlation * c.correlation; }

bool stronger(const Conditional& a, const Conditional& b) {
  const double ka = strength_key(a), kb = strength_key(b);
  if (ka != kb) return ka < kb;
  if (a.dependent_handle != b.dependent_handle) return a.dependent_handle < b.dependent_handle;
  if (a.dependent_dof != b.dependent_dof) return a.dependent_dof < b.dependent_dof;
  if (a.source_handle != b.source_handle) return a.source_handle < b.source_handle;
  return a.source_dof < b.source_dof;
}

// The z with P(|N(0, 1)| >= z) = p, by bisection on erfc (monotone; 200 halvings reach double
// precision from [0, 40]).
double two_sided_normal_quantile(double p) {
  double lo = 0.0, hi = 40.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Fisher's z of a sample correlation: atanh(rho) sqrt(n - 3) is ~N(0, 1) when there is none.
double fisher_z(double rho, int n) {
  if (n <= 3) return 0.0;
  const double r = std::min(std::abs(rho), 1.0 - 1e-15);
  return std::atanh(r) * std::sqrt(static_cast<double>(n - 3));
}

// Zero variance up to rounding: relative to the magnitude of the values.
bool has_variance(double std, double mean) { return std > 1e-9 * std::max(1.0, std::abs(mean)); }

using detail::find_root;

int variable_id(int handle, Dof dof) { return handle * kDofCount + static_cast<int>(dof); }

bool is_rotation(Dof dof) { return dof == Dof::Rx || dof == Dof::Ry || dof == Dof::Rz; }
bool is_translation(Dof dof) { return dof == Dof::Tx || dof == Dof::Ty || dof == Dof::Tz; }
bool is_radius_or_length(Dof dof) { return dof == Dof::R || dof == Dof::L; }

// The world axis (0 x, 1 y, 2 z) of a centre or span DOF, -1 for the others.
int translation_or_span_axis(Dof dof) {
  switch (dof) {
    case Dof::Tx:
    case Dof::Sx:
      return 0;
    case Dof::Ty:
    case Dof::Sy:
      return 1;
    case Dof::Tz:
    case Dof::Sz:
      return 2;
    default:
      return -1;
  }
}

constexpr double kPi = 3.14159265358979323846;

}  // namespace

RelationForest relation_forest(const std::vector<Conditional>& conditionals, double identity_tolerance,
                               double within_segment_tolerance) {
  RelationForestOptions options;
  options.identity_tolerance = identity_tolerance;
  options.within_segment_tolerance = within_segment_tolerance;
  return relation_forest(conditionals, options);
}

bool geometric_identity(const Conditional& c, const RelationForestOptions& options) {
  if (c.dependent_dof != c.source_dof || c.dependent_handle == c.source_handle) return false;
  if (c.dependent_handle < 0 || c.source_handle < 0) return false;
  const auto i = static_cast<std::size_t>(c.dependent_handle), j = static_cast<std::size_t>(c.source_handle);
  // Mirror images: the two copies of a mirrored part.
  if (i < options.symmetric_pair.size() && options.symmetric_pair[i] == c.source_handle) return true;
  // One primitive's centre or extent along an axis in both faces' planes.
  if (!c.same_primitive || i >= options.plane_normal.size() || j >= options.plane_normal.size()) return false;
  const int axis = translation_or_span_axis(c.dependent_dof);
  const Eigen::Vector3d& ni = options.plane_normal[i];
  const Eigen::Vector3d& nj = options.plane_normal[j];
  if (axis < 0 || !(ni.squaredNorm() > 0.0) || !(nj.squaredNorm() > 0.0)) return false;
  const double in_plane = std::sin(options.in_plane_deg * kPi / 180.0);
  if (std::abs(ni[axis]) <= in_plane && std::abs(nj[axis]) <= in_plane) return true;
  // Opposite faces of one primitive are translates of each other along their normal: every extent
  // is the same, however the primitive is turned.
  const bool extent = c.dependent_dof == Dof::Sx || c.dependent_dof == Dof::Sy || c.dependent_dof == Dof::Sz;
  return extent && ni.normalized().dot(nj.normalized()) <= -std::cos(options.in_plane_deg * kPi / 180.0);
}

RelationForest relation_forest(const std::vector<Conditional>& conditionals, const RelationForestOptions& options) {
  for (double t : {options.identity_tolerance, options.within_segment_tolerance}) {
    if (!(t >= 0.0 && t < 1.0)) throw InputError("relation forest: identity tolerances must be in [0, 1)");
  }
  if (!(options.in_plane_deg >= 0.0 && options.in_plane_deg < 90.0)) {
    throw InputError("relation forest: in_plane_deg must be in [0, 90)");
  }
  if (!(options.size_agreement >= 0.0 && options.size_agreement <= 1.0)) {
    throw InputError("relation forest: size_agreement must be in [0, 1]");
  }
  int max_handle = -1;
  for (const Conditional& c : conditionals) max_handle = std::max({max_handle, c.dependent_handle, c.source_handle});
  std::vector<int> parent(static_cast<std::size_t>((max_handle + 1) * kDofCount));
  for (std::size_t v = 0; v < parent.size(); ++v) parent[v] = static_cast<int>(v);
  const auto orientation = [&](const Conditional& c) {
    return options.orientation_within_segment && c.same_segment && (is_rotation(c.dependent_dof) || is_rotation(c.source_dof));
  };
  // Two sizes of two parts that are comparable (one axis, or a radius or length) but differ.
  const auto sizes_disagree = [&](const Conditional& c) {
    if (c.same_segment || options.size_agreement >= 1.0) return false;
    const auto size = [](Dof d) { return !is_translation(d) && !is_rotation(d); };
    if (!size(c.dependent_dof) || !size(c.source_dof)) return false;
    const int a = translation_or_span_axis(c.dependent_dof), b = translation_or_span_axis(c.source_dof);
    if (a >= 0 && b >= 0 && a != b) return false;
    double u = std::abs(c.mean_dependent), v = std::abs(c.mean_source);
    const bool radius_u = c.dependent_dof == Dof::R, radius_v = c.source_dof == Dof::R;
    if (radius_u && !radius_v) u *= 2.0;  // a radius against a span across it (or a length)
    if (radius_v && !radius_u) v *= 2.0;
    return std::abs(u - v) > options.size_agreement * std::max(u, v);
  };
  const auto identity = [&](const Conditional& c) {
    const double tolerance = c.same_segment ? std::max(options.identity_tolerance, options.within_segment_tolerance)
                                            : options.identity_tolerance;
    return (strength_key(c) <= tolerance && !sizes_disagree(c)) || orientation(c) || geometric_identity(c, options);
  };
  // A centre along one axis related to a centre, span or angle along another, between two parts.
  const auto cross_axis_placement = [&](const Conditional& c) {
    if (!options.cross_axis_placements_last || c.same_segment) return false;
    if (!is_translation(c.dependent_dof) && !is_translation(c.source_dof)) return false;
    if (is_radius_or_length(c.dependent_dof) || is_radius_or_length(c.source_dof)) return false;
    return translation_or_span_axis(c.dependent_dof) != translation_or_span_axis(c.source_dof) && !identity(c);
  };
  // A span along the axis the handle's faces are thin in (RelationForestOptions::thickness_axis).
  const auto thickness = [&](int handle, Dof dof) {
    if (is_translation(dof)) return false;
    const auto h = static_cast<std::size_t>(handle);
    const int axis = translation_or_span_axis(dof);
    if (axis >= 0 && h < options.turned_span_axes.size() && ((options.turned_span_axes[h] >> axis) & 1) != 0) return true;
    return axis >= 0 && ((h < options.thickness_axis.size() && options.thickness_axis[h] == axis) ||
                         (h < options.slab_axis.size() && options.slab_axis[h] == axis));
  };
  // A centre along the handle's own normal (RelationForestOptions::normal_centre_axis).
  const auto normal_centre = [&](int handle, Dof dof) {
    if (static_cast<std::size_t>(handle) >= options.normal_centre_axis.size()) return false;
    const int axis = options.normal_centre_axis[static_cast<std::size_t>(handle)];
    return axis >= 0 && is_translation(dof) && translation_or_span_axis(dof) == axis;
  };
  // Placements after sizes (RelationForestOptions::placements_last).
  const auto deferred = [&](const Conditional& c) {
    if (options.placements_last && (is_translation(c.dependent_dof) || is_translation(c.source_dof))) return !identity(c);
    return cross_axis_placement(c);
  };
  RelationForest forest;
  const bool two_walks = options.cross_axis_placements_last || options.placements_last;
  for (int pass = 0; pass < (two_walks ? 2 : 1); ++pass) {
    for (std::size_t k = 0; k < conditionals.size(); ++k) {
      const Conditional& c = conditionals[k];
      if (c.dependent_handle < 0 || c.source_handle < 0) continue;
      if (thickness(c.dependent_handle, c.dependent_dof) || thickness(c.source_handle, c.source_dof)) continue;
      if (normal_centre(c.dependent_handle, c.dependent_dof) || normal_centre(c.source_handle, c.source_dof)) continue;
      if (deferred(c) != (pass == 1)) continue;
      const int a = find_root(parent, variable_id(c.dependent_handle, c.dependent_dof));
      const int b = find_root(parent, variable_id(c.source_handle, c.source_dof));
      if (a == b) continue;
      parent[static_cast<std::size_t>(a)] = b;
      (identity(c) ? forest.identities : forest.significant).push_back(static_cast<int>(k));
    }
  }
  return forest;
}

RelationForestOptions relation_forest_options(const LearnOptions& options, const std::vector<Handle>& handles) {
  RelationForestOptions out;
  out.identity_tolerance = options.identity_tolerance;
  out.within_segment_tolerance = options.identity_tolerance_within_segment;
  if (options.mirror_identities) {
    for (const Handle& h : handles) out.symmetric_pair.push_back(h.symmetric_pair);
  }
  out.orientation_within_segment = options.orientation_identities;
  if (options.primitive_identities) {
    for (const Handle& h : handles) {
      out.plane_normal.push_back(h.family == SurfaceFamily::Plane ? h.normal : Eigen::Vector3d::Zero());
    }
    out.in_plane_deg = std::min(options.rotation_std_deg, 89.0);
  }
  if (options.slab_ratio > 0.0) {
    // A thin part's faces across its thickness: a wing's leading edge spans its span and, along
    // the third axis, only the airfoil's thickness and the dihedral's rise.
    for (const Handle& h : handles) {
      std::array<double, 3> span = {0.0, 0.0, 0.0};
      for (const DofStatistics& d : h.dofs) {
        const int a = translation_or_span_axis(d.dof);
        if (a >= 0 && !is_translation(d.dof)) span[static_cast<std::size_t>(a)] = std::abs(d.mean);
      }
      const double largest = *std::max_element(span.begin(), span.end());
      int axis = -1;
      for (int a = 0; a < 3; ++a) {
        const double s = span[static_cast<std::size_t>(a)];
        if (s > 0.0 && s < options.slab_ratio * largest && (axis < 0 || s < span[static_cast<std::size_t>(axis)])) axis = a;
      }
      out.slab_axis.push_back(h.family == SurfaceFamily::Plane ? axis : -1);
    }
  }
  out.cross_axis_placements_last = options.cross_axis_placements_last;
  out.placements_last = options.placements_last;
  out.size_agreement = options.size_identity_agreement;
  // Per planar handle the world axis its mean normal lies within rotation_std_deg of, or -1.
  const double limit = std::min(options.rotation_std_deg, 89.0);
  const double aligned = std::cos(limit * kPi / 180.0);
  std::vector<int> normal_axis;
  for (const Handle& h : handles) {
    int axis = -1;
    for (int a = 0; a < 3 && h.family == SurfaceFamily::Plane; ++a) {
      if (std::abs(h.normal[a]) >= aligned) axis = a;
    }
    normal_axis.push_back(axis);
  }
  // A face's extent along its own normal is its thickness: zero for a flat face, measured only
  // through the face's small turns between models, so it relates to nothing but its own tilt.
  // Its centre along that normal mixes its primitive's centre and extent (skip_normal_centres).
  if (options.skip_normal_spans) out.thickness_axis = normal_axis;
  if (options.skip_normal_centres) out.normal_centre_axis = normal_axis;
  if (options.skip_turned_spans) {
    // A face that lies in a world plane but is turned within it (a swept wing's top face, its
    // length along the span turned by the sweep): its spans along the plane's two axes each mix
    // its length and its width.
    for (std::size_t k = 0; k < handles.size(); ++k) {
      const int a = normal_axis[k];
      int axes = 0;
      for (const DofStatistics& d : handles[k].dofs) {
        if (a < 0 || d.dof != (a == 0 ? Dof::Rx : a == 1 ? Dof::Ry : Dof::Rz)) continue;
        const double off = std::fmod(std::abs(d.mean), 90.0);
        if (std::min(off, 90.0 - off) > limit) axes = 7 & ~(1 << a);
      }
      out.turned_span_axes.push_back(axes);
    }
  }
  return out;
}

std::vector<Conditional> learn_conditionals(const std::vector<Handle>& handles, const LearnOptions& options,
                                            int threads, const std::vector<Abstraction>* abstractions) {
  std::vector<std::vector<ModelValues>> values(handles.size());
  // With condition_on "varying", variation below a DOF's fixing threshold (what YK14 deem too
  // limited to be a degree of freedom) is not conditioned on.
  const bool only_varying = options.condition_on == "varying";
  std::vector<std::array<bool, kDofCount>> varies(handles.size());
  for (std::size_t h = 0; h < handles.size(); ++h) {
    values[h] = per_model_values(handles[h], abstractions);
    varies[h].fill(false);
    for (const DofStatistics& d : handles[h].dofs) {
      varies[h][static_cast<int>(d.dof)] = d.std > 0 && (!only_varying || d.std >= d.threshold);
    }
  }
  const std::size_t min_models = static_cast<std::size_t>(std::max(2, options.min_shared_models));

  std::vector<std::vector<Conditional>> per_handle(handles.size());
  std::vector<long long> tests(handles.size(), 0);
  parallel_for(handles.size(), threads, [&](std::size_t i) {
    std::vector<Conditional>& out = per_handle[i];
    for (std::size_t j = 0; j < handles.size(); ++j) {
      if (j == i && !options.within_handle) continue;
      // Models holding both handles: merge of the two shape-sorted lists.
      std::vector<std::pair<const ModelValues*, const ModelValues*>> shared;
      for (std::size_t a = 0, b = 0; a < values[i].size() && b < values[j].size();) {
        if (values[i][a].shape < values[j][b].shape) {
          ++a;
        } else if (values[i][a].shape > values[j][b].shape) {
          ++b;
        } else {
          shared.emplace_back(&values[i][a++], &values[j][b++]);
        }
      }
      if (shared.size() < min_models) continue;
      bool same_segment = true, same_primitive = true;
      for (const auto& [vi, vj] : shared) {
        same_segment = same_segment && vi->segment >= 0 && vi->segment == vj->segment;
        same_primitive = same_primitive && same_segment && vi->piece >= 0 && vi->piece == vj->piece;
      }
      for (int di = 0; di < kDofCount; ++di) {
        for (int dj = 0; dj < kDofCount; ++dj) {
          if (!varies[i][di] || !varies[j][dj] || (i == j && di == dj)) continue;
          std::vector<std::pair<double, double>> xy;  // (k_i, k_j)
          for (const auto& [vi, vj] : shared) {
            if (vi->defined[di] && vj->defined[dj]) xy.emplace_back(vi->value[di], vj->value[dj]);
          }
          if (xy.size() < min_models) continue;
          const double n = static_cast<double>(xy.size());
          double mi = 0.0, mj = 0.0;
          for (const auto& [x, y] : xy) {
            mi += x;
            mj += y;
          }
          mi /= n;
          mj /= n;
          double sii = 0.0, sjj = 0.0, sij = 0.0;
          for (const auto& [x, y] : xy) {
            sii += (x - mi) * (x - mi);
            sjj += (y - mj) * (y - mj);
            sij += (x - mi) * (y - mj);
          }
          const double std_i = std::sqrt(sii / (n - 1.0)), std_j = std::sqrt(sjj / (n - 1.0));
          if (!has_variance(std_i, mi) || !has_variance(std_j, mj)) continue;
          ++tests[i];
          const double rho = std::clamp(sij / std::sqrt(sii * sjj), -1.0, 1.0);
          if (std::abs(rho) < options.min_correlation) continue;
          Conditional c;
          c.dependent_handle = static_cast<int>(i);
          c.dependent_dof = static_cast<Dof>(di);
          c.source_handle = static_cast<int>(j);
          c.source_dof = static_cast<Dof>(dj);
          c.mean_dependent = mi;
          c.mean_source = mj;
          c.slope = rho * std_i / std_j;                                 // YK14 Eq. 3, conditional mean
          c.residual_std = std_i * std::sqrt(std::max(0.0, 1.0 - rho * rho));  // and its spread
          c.correlation = rho;
          c.count = static_cast<int>(xy.size());
          c.same_segment = same_segment;
          c.same_primitive = same_primitive;
          out.push_back(c);
        }
      }
    }
  });

  // Thousands of DOF pairs are tested, so some correlate strongly by chance on a few models:
  // keep those significant at the family-wise level (Bonferroni over all tests).
  long long total = 0;
  for (long long t : tests) total += t;
  const double z_min = total > 0 ? two_sided_normal_quantile(options.significance / static_cast<double>(total)) : 0.0;
  std::vector<Conditional> all;
  for (auto& list : per_handle) {
    list.erase(std::remove_if(list.begin(), list.end(),
                              [&](const Conditional& c) { return fisher_z(c.correlation, c.count) < z_min; }),
               list.end());
    all.insert(all.end(), list.begin(), list.end());
  }
  std::sort(all.begin(), all.end(), stronger);

  // The cap keeps handles.json small; the relation forest's edges stay whatever the cap, so that
  // the most significant statistics are never cut (the forest of the kept list is the same).
  const RelationForest forest = relation_forest(all, relation_forest_options(options, handles));
  std::vector<char> keep(all.size(), 0);
  for (int k : forest.significant) keep[static_cast<std::size_t>(k)] = 1;
  for (int k : forest.identities) keep[static_cast<std::size_t>(k)] = 1;
  std::vector<int> taken(handles.size() * kDofCount, 0);
  for (std::size_t k = 0; k < all.size(); ++k) {
    // A DOF given the same DOF of the handle's mirror image (left and right wheels' radii) is kept
    // whatever the cap: it is what an edit of one side propagates to the other with.
    const Conditional& c = all[k];
    if (c.dependent_dof == c.source_dof && handles[static_cast<std::size_t>(c.dependent_handle)].symmetric_pair == c.source_handle) {
      keep[k] = 1;
      continue;
    }
    int& n = taken[static_cast<std::size_t>(variable_id(all[k].dependent_handle, all[k].dependent_dof))];
    if (n < options.max_conditionals_per_dof) {
      keep[k] = 1;
      ++n;
    }
  }
  std::vector<Conditional> kept;
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (keep[k]) kept.push_back(all[k]);
  }
  return kept;
}

}  // namespace cohandle
