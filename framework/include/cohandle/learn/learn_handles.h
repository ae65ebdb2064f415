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
/// See docs/learning.md for the formulas each field enters.
struct COHANDLE_EXPORT LearnOptions {
  double translation_std = 0.05;   ///< t fixed below this std, in units of the unit-diagonal box; > 0
  double rotation_std_deg = 10.0;  ///< θ fixed below this std, degrees; > 0
  double scale_std = 0.05;         ///< s, r, l fixed below this std, as a fraction of the largest span; > 0
  double family_threshold = 0.9;   ///< a cluster takes a family when its probability reaches this; (0, 1]
  double range_sigmas = 3.0;       ///< half-width of a ranged DOF's admissible range, in std; > 0
  /// "relative": C^p = 1 - σ3/σ2 on standard deviations (any flat patch scores ~1);
  /// "printed": YK14's C^p = 2(λ2 - λ3)/(λ1 + λ2 + λ3) on eigenvalues (needs λ1 ≈ λ2).
  std::string planarity = "relative";
  /// "constrained": fixed below the threshold, else free (YK14 default); "ranged": every DOF
  /// ranged to mean ± range_sigmas·std; "unconstrained": every DOF free.
  std::string dof_mode = "constrained";
  int min_shared_models = 4;         ///< a conditional needs both handles in this many models; >= 4
  double min_correlation = 0.5;      ///< conditionals with |ρ| below this are dropped; [0, 1]
  double significance = 0.05;        ///< family-wise level of the correlation test (Bonferroni); (0, 1]
  /// Also learn conditionals between two DOFs of one handle (a wheel's centre height and its
  /// radius, when it stands on the floor); YK14's conditionals pair two handles only (false).
  bool within_handle = true;
  int max_conditionals_per_dof = 8;  ///< strongest conditionals kept per dependent (handle, DOF), besides the relation forest's; >= 1
  /// "all": conditionals on every DOF with variance; "varying": only on DOFs at or above their
  /// fixing threshold.
  std::string condition_on = "all";
  /// Two DOFs with 1 - rho^2 at or below this measure one quantity (an identity, not a relation);
  /// [0, 1).
  double identity_tolerance = 0.01;
  /// The same for two DOFs of one part (Conditional::same_segment): a part built from a few
  /// parameters restates each of them in many DOFs (an arch's length is twice its height), up to
  /// its tessellation; [0, 1).
  double identity_tolerance_within_segment = 0.04;
  /// A DOF and the same DOF of its handle's mirror image (Handle::symmetric_pair) are one
  /// quantity in the relation forest, whatever their correlation (RelationForestOptions).
  bool mirror_identities = true;
  /// Within one part, conditionals with a rotation DOF on either side are identities in the
  /// relation forest: restatements of the part's orientation (RelationForestOptions).
  bool orientation_identities = true;
  /// Two planar faces of one primitive whose planes contain the same world axis (within
  /// rotation_std_deg) measure its centre and extent along that axis: the same t or s DOF of both
  /// is an identity in the relation forest (RelationForestOptions).
  bool primitive_identities = true;
  /// A planar handle's span along the world axis of its own normal (mean normal within
  /// rotation_std_deg of that axis: a face's thickness, which only its small turns between models
  /// make non-zero) is not a size: its conditionals are learned (propagation uses them) but are no
  /// edges of the relation forest (RelationForestOptions::thickness_axis).
  bool skip_normal_spans = true;
  /// A planar handle's centre along the world axis of its own normal (within rotation_std_deg)
  /// is no edge of the relation forest either: a box face sits at the box's centre ± half its
  /// extent, a mixture of a placement and a size that the box's other faces measure apart (their
  /// in-plane centre and span). Its conditionals are learned (RelationForestOptions::normal_centre_axis).
  bool skip_normal_centres = true;
  /// A planar handle whose smallest mean span is below this share of its largest spans a slab
  /// across its thickness (a wing's leading edge, whose plane is turned off the world axes with
  /// the wing's sweep): that span is no edge of the relation forest (for a face aligned with the
  /// world axes it is the span along its normal, as for skip_normal_spans;
  /// RelationForestOptions::slab_axis). 0 turns it off; [0, 1].
  double slab_ratio = 0.2;
  /// A planar handle whose faces lie in a world plane (normal within rotation_std_deg of axis a)
  /// but are turned within it (their mean angle about a, θ_a, more than rotation_std_deg off
  /// every multiple of 90°: a swept wing's top face) spans the plane's two other axes each with a
  /// mixture of its length and its width: those spans are no edges of the relation forest
  /// (RelationForestOptions::turned_span_axes). Their conditionals are learned.
  bool skip_turned_spans = true;
  /// In the relation forest, a relation between two parts that pairs a centre along one world
  /// axis with a centre, span or angle along another (an engine's spanwise position with the
  /// fuselage's length) enters after every other statistic and is ranked after them: a part is
  /// placed along an axis by sizes along the same axis, so such a relation is the parts' common
  /// scale, not a coupling (RelationForestOptions::cross_axis_placements_last).
  bool cross_axis_placements_last = true;
  /// Every relation with a centre on either side (a placement: a wheel's tz, a stabiliser's ty)
  /// enters the relation forest, and its ranking, after the relations between sizes and angles:
  /// a part is placed by the sizes of the parts it sits on, so its position restates them, mixed
  /// (RelationForestOptions::placements_last). Includes the cross-axis placements above.
  bool placements_last = true;
  /// Between two parts, two comparable sizes within identity_tolerance are one quantity only
  /// when their means agree within this share (RelationForestOptions::size_agreement); [0, 1],
  /// 1 for no such test.
  double size_identity_agreement = 0.05;
  /// "collection": length DOFs in the collection's frame (each model's unit-diagonal frame scaled
  /// by its size over the mean size, so that sizes stay comparable); "unit": each model's own
  /// unit-diagonal frame (YK14 §4.2's normalisation).
  std::string statistics_frame = "collection";
  /// Where translations are measured from: "floor" (default), the vertical (y) DOF ty from the
  /// model's lowest point, so that a height is a height above the ground the model stands on (a
  /// wheel's centre height is its radius, which the statistics then see); "center", from the
  /// centre of the model's bounding box (the normalised frame's origin), which moves with every
  /// change of the model's height.
  std::string translation_origin = "floor";
  double contact_distance = 0.01;    ///< surfaces closer than this touch, unit-diagonal box units; >= 0
  double cubic_gain = 0.5;           ///< a free-form patch is cubic when that scales the quadratic's rms by <= this; (0, 1]
  bool is_valid(std::string* why) const;
};

/// The schema of LearnOptions, for pipeline validation and `plugins inspect`-style listings.
COHANDLE_EXPORT ParamSchema learn_options_schema();
/// LearnOptions from validated parameters (every key present).
COHANDLE_EXPORT LearnOptions learn_options_from_json(const nlohmann::json& params);

struct LearnResult {
  HandleModel model;
  std::vector<Abstraction> co_constrained;  ///< the abstractions with clustered surfaces refit (YK14 §4.3)
  std::vector<std::string> notes;           ///< the fallbacks taken (one model, degenerate surfaces, ...)
};

/// Learns the handle model. `abstractions` has one entry per shape of `collection`, in the
/// collection's order and in its normalised frame; `clustering` covers their surfaces (surfaces it
/// leaves out are copied unchanged and get no handle). Every non-empty cluster becomes one
/// handle, in cluster-id order. Degenerate input (one model, a cluster of one surface, zero
/// variance, zero-area surfaces) gives documented fallbacks recorded in `notes`, never NaN.
/// Throws InputError for inconsistent input (sizes, out-of-range references, non-finite
/// samples) or invalid options. Deterministic whatever `threads` (<= 0: all hardware threads).
COHANDLE_EXPORT LearnResult learn_handle_model(const Collection& collection, const Segmentation& segmentation,
                                               const std::vector<Abstraction>& abstractions,
                                               const Clustering& clustering, const LearnOptions& options,
                                               int threads);

}  // namespace cohandle
