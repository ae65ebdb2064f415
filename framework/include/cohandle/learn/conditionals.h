#pragma once
// Pairwise conditional statistics among handles (YK14 §4.4, Eq. 3).
#include <vector>

#include <Eigen/Core>

#include "cohandle/learn/learn_handles.h"

namespace cohandle {

/// The relation forest of `conditionals` (sorted strongest first): Kruskal's maximum spanning
/// forest over the DOF variables (handle, DOF) with edges weighted by ρ² — for Gaussians the
/// Chow–Liu forest, the tree-shaped joint that keeps the most mutual information. A conditional
/// enters when it links two variables not yet connected by stronger ones, so statistics implied by
/// stronger ones (the twelve pairs among four equal wheel radii) are left out. Forest edges with
/// 1 − ρ² ≤ identity_tolerance (≤ max(identity_tolerance, within_segment_tolerance) for a
/// conditional within one segment, Conditional::same_segment) go to `identities` (two
/// measurements of one quantity), the others
/// to `significant`; both are indices into `conditionals`, strongest first. Of the two directions
/// of a pair the first in `conditionals` is taken. identity_tolerance in [0, 1).
struct RelationForest {
  std::vector<int> significant;
  std::vector<int> identities;
};
COHANDLE_EXPORT RelationForest relation_forest(const std::vector<Conditional>& conditionals, double identity_tolerance,
                                               double within_segment_tolerance = 0.0);

/// What makes a forest edge an identity (two measurements of one quantity) in the overload below.
struct RelationForestOptions {
  double identity_tolerance = 0.01;        ///< 1 − ρ² at or below this: one quantity; [0, 1)
  double within_segment_tolerance = 0.0;   ///< the same for two DOFs of one part (Conditional::same_segment); [0, 1)
  /// Per handle its mirror image (Handle::symmetric_pair, −1 for none), or empty for none: a DOF
  /// and the same DOF of the handle's mirror image are one quantity measured on the two copies of
  /// a mirrored part (tx with its sign flipped), whatever their ρ, which only measures the
  /// tessellation noise between the copies.
  std::vector<int> symmetric_pair;
  /// Within one part (Conditional::same_segment), a conditional with a rotation DOF (rx, ry, rz)
  /// on either side is an identity: the faces of a primitive share its orientation, so their
  /// angles restate it, and a face's centre or span correlates with that orientation through the
  /// primitive's own geometry (a box turned about y moves its side faces' centres in x and widens
  /// its spans), not through a relation between quantities.
  bool orientation_within_segment = false;
  /// Per handle the outward normal of its faces when it is a plane (Handle::normal), the zero
  /// vector otherwise; or empty for none. Two planar faces of one primitive
  /// (Conditional::same_primitive) whose planes both contain the world axis a, within
  /// `in_plane_deg` (|n·e_a| ≤ sin in_plane_deg for both normals), both measure the primitive's
  /// centre and extent along a: their conditional of ta on ta, or of sa on sa, is an identity,
  /// whatever the ρ left by the primitive's small turns between models.
  std::vector<Eigen::Vector3d> plane_normal;
  double in_plane_deg = 10.0;  ///< [0, 90)
  /// Walk in two passes: first every conditional except the cross-axis placements, then those. A
  /// cross-axis placement is a conditional between two parts (not Conditional::same_segment) that
  /// is no identity by the rules above and pairs a centre DOF (tx, ty, tz) along one world axis
  /// with a centre or span along another axis or with an angle (not with r or l, which have no
  /// world axis). `significant` then lists the first pass's relations, strongest first, followed
  /// by the second pass's, strongest first.
  bool cross_axis_placements_last = false;
  /// Walk in two passes with every placement in the second: a conditional with a centre DOF
  /// (tx, ty, tz) on either side that is no identity. Sizes and angles link the quantities first;
  /// a part's position follows from the sizes of the parts it sits on. Includes the cross-axis
  /// placements.
  bool placements_last = false;
  /// Between two parts (not Conditional::same_segment), an edge within identity_tolerance that
  /// pairs two comparable sizes — spans along one axis, or a radius or length with a span or with
  /// each other — is an identity only when their means agree within this share of the larger (a
  /// radius counted as half a span across it): copies of one part share their sizes, while a part
  /// sized to another (a wheel housing 1.15 times its wheel's radius) relates to it however tight
  /// the relation. 1 accepts every such edge; [0, 1].
  double size_agreement = 1.0;
  /// Per handle the world axis (0 x, 1 y, 2 z) along which its faces are thin — a planar handle's
  /// normal axis — or −1; empty for none. A conditional with that handle's span along that axis
  /// (sx, sy or sz) on either side is no edge of the forest: the span is the face's thickness,
  /// which only its small turns make non-zero.
  std::vector<int> thickness_axis;
  /// Per handle the world axis along which its centre is left out of the forest — a planar
  /// handle's normal axis — or −1; empty for none. A conditional with that handle's centre along
  /// that axis (tx, ty or tz) on either side is no edge of the forest: a face of a box sits at the
  /// box's centre plus or minus half its extent along its normal, a mixture of a placement and a
  /// size that the box's other faces measure apart (their centre and span along that axis, which
  /// lies in their planes).
  std::vector<int> normal_centre_axis;
  /// Per handle the world axis of a slab's thickness, or −1; empty for none. A conditional with that handle's span along that axis on either side is no edge of the
  /// forest: the extent of a thin part (a wing, a fin) across its thickness is the airfoil's
  /// thickness plus the tilt of the part (a wing's dihedral rise), not a size that is designed.
  std::vector<int> slab_axis;
  /// Per handle a bit mask of world axes (bit a for axis a) whose spans are left out of the
  /// forest, or 0; empty for none: a face turned within its plane (LearnOptions::skip_turned_spans)
  /// spans each in-plane world axis with a mixture of its own length and width.
  std::vector<int> turned_span_axes;
};

/// Whether the geometry alone says that the two DOFs of `c` measure one quantity, whatever their
/// ρ: a DOF and the same DOF of its handle's mirror image (`symmetric_pair`), or the same centre
/// or extent DOF of two planar faces of one primitive along an axis in both their planes
/// (`plane_normal`, `in_plane_deg`), or the same extent DOF of two opposite faces of one
/// primitive (normals within `in_plane_deg` of antiparallel: translates of each other, so every
/// extent agrees however the box is turned). The tolerance and orientation rules are not part of it: they
/// relate different quantities that follow each other.
COHANDLE_EXPORT bool geometric_identity(const Conditional& c, const RelationForestOptions& options);

/// The relation forest as above (same order, same Kruskal walk; with
/// cross_axis_placements_last, two walks) with the identity rules of `options`: an edge is an
/// identity when it is within its tolerance, joins a DOF with the same DOF of its handle's mirror
/// image, (orientation_within_segment) relates a rotation within one part, or joins the same
/// centre or extent DOF of two faces of one primitive along an axis in both their planes. Throws
/// InputError for a tolerance outside [0, 1) or in_plane_deg outside [0, 90).
COHANDLE_EXPORT RelationForest relation_forest(const std::vector<Conditional>& conditionals,
                                               const RelationForestOptions& options);

/// The RelationForestOptions of a learn run: LearnOptions' tolerances, the handles' mirror
/// images when options.mirror_identities, orientation_within_segment =
/// options.orientation_identities, and with options.primitive_identities the planar handles'
/// normals and in_plane_deg = options.rotation_std_deg (a face turned less than the rotation
/// threshold counts as aligned); cross_axis_placements_last = options.cross_axis_placements_last;
/// with options.skip_normal_spans, per planar handle the world axis within
/// options.rotation_std_deg of its normal (Handle::normal) as thickness_axis, and with
/// options.skip_normal_centres the same axes as normal_centre_axis; with options.slab_ratio > 0,
/// per planar handle the axis of its smallest mean span (Handle::dofs) when that span is below
/// slab_ratio times its largest, as slab_axis; with options.skip_turned_spans, per planar handle
/// whose mean normal lies within options.rotation_std_deg of a world axis a and whose mean angle
/// about a lies more than rotation_std_deg off every multiple of 90°, the two other axes as
/// turned_span_axes.
COHANDLE_EXPORT RelationForestOptions relation_forest_options(const LearnOptions& options,
                                                              const std::vector<Handle>& handles);

/// For every ordered pair of distinct handles (i, j) present together in at least
/// options.min_shared_models models and every pair of DOFs with variance on both (with
/// condition_on "varying", only DOFs at or above their fixing threshold), a bivariate Gaussian
/// of (k_i, k_j) over those models (a handle with several instances in a model contributes their
/// mean) gives P(k_i | k_j): mean μ_i + ρ σ_i/σ_j (x - μ_j), variance σ_i²(1 - ρ²). Pairs with zero
/// variance on either side are skipped. Kept: |ρ| >= min_correlation and significant (Bonferroni),
/// then per dependent (handle, DOF) its max_conditionals_per_dof strongest, its conditional on the
/// same DOF of its symmetric pair (Handle::symmetric_pair) and every edge of the
/// relation forest of all kept ones (so relation_forest of the result is that forest); sorted by
/// 1 - ρ² (strongest first), ties by (dependent, dependent dof, source, source dof).
/// With `abstractions` (the ones the handles' instances refer to: HandleInstance::shape,
/// segment, surface), Conditional::same_primitive is set for pairs whose instances lie on one
/// connected piece of one segment's volume in every shared model; without, it is false.
/// Throws InputError when an instance refers to a surface `abstractions` does not have.
COHANDLE_EXPORT std::vector<Conditional> learn_conditionals(const std::vector<Handle>& handles,
                                                            const LearnOptions& options, int threads,
                                                            const std::vector<Abstraction>* abstractions = nullptr);

}  // namespace cohandle
