#pragma once
// How many of the generator's documented parameter couplings the learned conditionals find.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "cohandle/export.h"
#include "cohandle/generate/generator.h"
#include "cohandle/model/abstraction.h"
#include "cohandle/model/collection.h"
#include "cohandle/model/handle_model.h"

namespace cohandle {

struct COHANDLE_EXPORT CouplingRecallOptions {
  /// The K strongest conditionals searched: K = max(min_top, ceil(top_fraction · #conditionals)),
  /// at most #conditionals. HandleModel::conditionals is strongest first (smallest 1 − ρ²).
  double top_fraction = 0.1;  ///< [0, 1]
  int min_top = 20;           ///< >= 1
  /// A handle stands for a truth surface when at least this share of its instances map to it
  /// (so a handle of four wheel treads stands for each of them); (0, 1].
  double min_instance_share = 0.1;
  /// A DOF of a ranked statistic also stands for every DOF it is one quantity with by the
  /// geometry (geometric_identity in cohandle/learn/conditionals.h): the forest's identity edges
  /// between mirror images, or between faces of one primitive along an axis in both their planes,
  /// join classes of DOFs whose values are the same quantity in every model, and which member the
  /// forest's edge happens to name is tessellation noise (the cabin box's floor or its roof for
  /// the cabin's length).
  bool through_geometric_identities = true;
  /// The angle within which a plane contains an axis, for those identities: the learn stage's
  /// rotation_std_deg; [0, 90).
  double in_plane_deg = 10.0;
  /// With the handles' agreement with the truth surfaces (handle_truth_agreement), a handle's
  /// DOF witnesses a truth surface's DOF only when, over the handle's instances on that surface,
  /// the instances' values correlate with the surface's own (truth_surface_dofs in
  /// cohandle/learn/surface_truth.h) at least this much: a face's span across its own normal
  /// (the fuselage box's side face's sx against the cabin's, ρ 0.10 on the first airplanes)
  /// measures nothing of the surface. In [-1, 1]; -1 (the default) keeps every handle the
  /// witness table names. run_pipeline reports the recall both ways (docs/learning.md).
  double min_witness_agreement = -1.0;
  /// One ranked statistic recalls at most one coupling: the couplings are matched to the
  /// statistics that link them (a maximum matching). A box's z extent is one number, and a
  /// relation between two such extents may link both the spans and the chords the table lists
  /// for them; it counts once.
  bool one_coupling_per_statistic = true;
  bool is_valid(std::string* why) const;
};

struct CouplingRecall {
  int couplings = 0;  ///< documented couplings
  int recalled = 0;   ///< of them, found among the top K conditionals
  double recall = 0;  ///< recalled / couplings; 0 when there are no couplings
  int top = 0;        ///< K
  /// Per coupling (in the order given), the index into HandleModel::conditionals of the
  /// conditional among the first K that recalls it, or -1: the strongest that links its
  /// parameters, or with one_coupling_per_statistic the one the matching gives it.
  std::vector<int> recalled_by;
  /// Per coupling, its rank (0-based) in the whole ranked list, K or not: the first entry that
  /// links its parameters; -1 when none does.
  std::vector<int> rank;
  int ranked = 0;  ///< length of the ranked list (HandleModel::significant)
};

/// The truth surface names every handle of `model` stands for: each instance's surface maps to
/// its ground-truth surface by area of its support faces (surface_truth_ids); names held by at
/// least `min_instance_share` of the handle's instances are kept, sorted. `abstractions` are the
/// ones the instances index (the learn stage's input or its co-constrained output: both keep the
/// support faces). Throws InputError for a collection without truth, instances that name no
/// surface, or a share outside (0, 1].
COHANDLE_EXPORT std::vector<std::vector<std::string>> handle_truth_surfaces(
    const Collection& collection, const std::vector<Abstraction>& abstractions, const HandleModel& model,
    double min_instance_share);

/// Per handle, per (DOF, truth surface name) it stands for: the correlation, over the handle's
/// instances whose surface maps to that truth surface (surface_truth_ids), between each
/// instance's DOF value and the truth surface's own DOF measured on the same shape
/// (truth_surface_dofs), taken into the frame of the instance values (HandleModel::shape_scale,
/// shape_floor). Pairs where either side lacks the DOF are skipped; entries with fewer than 3
/// pairs, or where either side does not vary, are absent.
using HandleTruthAgreement = std::vector<std::map<std::pair<Dof, std::string>, double>>;

/// The agreement above for `model` learned from `collection` (`abstractions` as in
/// handle_truth_surfaces). Throws InputError for a collection without truth or instances that
/// name no surface.
COHANDLE_EXPORT HandleTruthAgreement handle_truth_agreement(const Collection& collection,
                                                            const std::vector<Abstraction>& abstractions,
                                                            const HandleModel& model);

/// A coupling `dependent ≈ factor · source + offset` is recalled when one of the K strongest
/// conditionals links, in either direction (Eq. 3 conditionals are ranked by 1 − ρ², symmetric in
/// the pair), a handle and DOF witnessing the dependent with a handle and DOF witnessing the
/// source. A handle witnesses parameter p with DOF k when it stands for a surface of a witness
/// of p (`handle_surfaces[h]`, see handle_truth_surfaces) and k is among that witness's DOFs;
/// with options.through_geometric_identities, a DOF witnesses p also when a DOF joined to it by
/// the geometric identities among `model.identities` does. With `agreement`, a handle
/// witnesses with DOF k only through a witness surface s it stands for whose agreement
/// (k, s) reaches options.min_witness_agreement.
/// `handle_surfaces` (and `agreement`, when given) has one entry per handle. Throws InputError
/// for invalid options, a size mismatch, or a conditional naming a missing handle.
COHANDLE_EXPORT CouplingRecall coupling_recall(const HandleModel& model,
                                               const std::vector<std::vector<std::string>>& handle_surfaces,
                                               const std::vector<Coupling>& couplings,
                                               const std::vector<ParameterWitness>& witnesses,
                                               const CouplingRecallOptions& options,
                                               const HandleTruthAgreement* agreement = nullptr);

/// The same for a generated collection: its truth's couplings and its family's witnesses
/// (family_info), and when options.min_witness_agreement > -1 the handles' agreement with the
/// truth surfaces (handle_truth_agreement). Throws InputError as above and for an unknown family.
COHANDLE_EXPORT CouplingRecall coupling_recall(const Collection& collection,
                                               const std::vector<Abstraction>& abstractions,
                                               const HandleModel& model, const CouplingRecallOptions& options);

/// The recall a learner that measured every generator parameter exactly would reach on the same
/// sample: the Chow–Liu forest of the parameters themselves (Kruskal's maximum spanning forest
/// on ρ² over the models of `truth`, parameters without variance left out), its edges ranked by
/// 1 − ρ², and a coupling recalled when it is one of the first K edges, K as in coupling_recall.
/// It separates what the sample holds (its size, the couplings' noise) from what the handles'
/// DOFs measure of it. `ranked` is the number of forest edges, and `recalled_by` and `rank` hold
/// forest edge indices. Throws InputError for invalid
/// options or a truth with fewer than 3 models.
COHANDLE_EXPORT CouplingRecall parameter_forest_recall(const GroundTruth& truth, const CouplingRecallOptions& options);

}  // namespace cohandle
