#pragma once
// Seed clusters and surface features (YK14 §4.2), computed by the host before a clusterer runs.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/clustering.h"
#include "cohandle/model/collection.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/stages/clusterer.h"

namespace cohandle {

/// Which abstractions of one segment name have their surfaces compared by Eq. 1.
enum class SeedPartners {
  All,      ///< every pair of abstractions (YK14's definition; the pairs grow as the square)
  Nearest,  ///< each abstraction with its `partner_count` nearest by segment-box dimensions
  Auto,     ///< All for a segment name with at most `all_partners_up_to` abstractions, else Nearest
};

struct COHANDLE_EXPORT SeedOptions {
  double distance_factor = 0.1;   ///< YK14 Eq. 1 rule: D_IJ <= factor * sqrt(2 Area(I) + 2 Area(J)); > 0
  int samples_per_surface = 128;  ///< points sampled uniformly (by area) on each surface for D_IJ; >= 8
  int curvature_bins = 16;        ///< bins of the normal-curvature histogram (YK14: 16); >= 3
  /// Skip pairs that provably cannot join (their boxes' gap, partial Eq. 1 sums past the
  /// threshold). The seeds are the same either way; false measures every pair (the check the
  /// tests make).
  bool bounds = true;
  /// Which pairs of abstractions of a segment name are compared (docs/clustering.md, "Partners").
  /// Auto keeps YK14's all pairs on paper-sized collections and compares nearest partners beyond.
  SeedPartners partners = SeedPartners::Auto;
  /// Nearest: each abstraction's partners are the `partner_count` abstractions of its segment
  /// name whose segment boxes (normalised frame) have the closest dimensions, plus every
  /// abstraction that has it among its own nearest; >= 1.
  int partner_count = 24;
  /// Auto: segment names with at most this many abstractions compare all pairs; >= 1.
  int all_partners_up_to = 100;
  /// False, naming the option, its value and the bound, when an option is out of range.
  bool is_valid(std::string* why) const;
};

/// "all", "nearest" or "auto".
COHANDLE_EXPORT std::string to_string(SeedPartners partners);
/// The SeedPartners named "all", "nearest" or "auto"; throws InputError for another name.
COHANDLE_EXPORT SeedPartners seed_partners_from_string(const std::string& name);

/// Every surface of every abstraction, in (shape, segment, surface) order.
COHANDLE_EXPORT std::vector<SurfaceRef> list_surfaces(const std::vector<Abstraction>& abstractions);

/// Seed clusters (YK14 §4.2): abstractions of equivalent segments (same segment name) of all
/// shapes are aligned by translating and anisotropically scaling their bounding boxes onto each
/// other; surfaces I, J of equivalent segments are joined when D_IJ (Eq. 1, mean closest-point
/// distances both ways over uniform samples) <= distance_factor * sqrt(2 Area(I) + 2 Area(J)).
/// Joins are transitive, made in increasing D_IJ / threshold, and a join that would put two
/// surfaces of one abstraction into one seed is refused (so within a pair of abstractions they
/// form a one-to-one matching). Only the pairs of abstractions that `options.partners` selects
/// are compared (all pairs with SeedPartners::All). Closest points are exact on the surfaces' triangles (`faces` of
/// the volume); a surface without faces is represented by its `samples`. Returns a seed id per
/// entry of `surfaces`, ids numbered in order of first appearance, and their count in
/// *seed_count. Throws InputError for invalid options or a reference that names no surface.
COHANDLE_EXPORT std::vector<int> seed_clusters(const std::vector<Abstraction>& abstractions,
                                               const std::vector<SurfaceRef>& surfaces, const SeedOptions& options,
                                               int threads, int* seed_count);

/// The 15-D feature of every surface (YK14 §4.2) on the unscaled surfaces: the three PCA vectors
/// e1 e2 e3 of its area (exact on its triangles, else of its samples; each scaled by the square
/// root of its eigenvalue and sign-fixed so that its largest component is positive), the
/// area-weighted outward normal n (`Surface::normal`), and κ1 κ2 κ3,
/// the projection of its `curvature_bins`-bin normal-curvature histogram (centred on its seed
/// cluster's mean histogram) onto the top three principal vectors of its seed cluster's
/// histograms; κ = 0 for a seed of one surface or of equal histograms. docs/clustering.md gives
/// the curvature estimate, the histogram range and the basis used for degenerate eigenvalues.
/// Returns #surfaces x 15. Throws InputError when `seed` does not match `surfaces`.
COHANDLE_EXPORT Eigen::MatrixXd surface_features(const std::vector<Abstraction>& abstractions,
                                                 const std::vector<SurfaceRef>& surfaces, const std::vector<int>& seed,
                                                 int seed_count, const SeedOptions& options, int threads);

/// list_surfaces + seed_clusters + surface_features, packed for a Clusterer.
COHANDLE_EXPORT ClusteringInput prepare_clustering(const Collection& collection, const Segmentation& segmentation,
                                                   const std::vector<Abstraction>& abstractions,
                                                   const SeedOptions& options, int threads);

}  // namespace cohandle
