#pragma once
// fit_primitives: a box, cylinder or sphere fitted to a segment's surface samples so that it
// covers a required share of them (YK14 §4.1: the segment abstraction covers 90 % of its
// segment), and the choice between them by fit error.
//
// Every fit is robust in the same way: its extents come from quantiles of the samples'
// coordinates in the primitive's frame, trimmed by a share τ of the samples at each end, and τ
// is the largest in [0, (1 - coverage) / 2] for which the primitive still covers `coverage` of
// the samples. A sample is covered when it is inside the primitive or outside by at most
// `tolerance`. With τ = 0 the primitive bounds every sample, so the required coverage is always
// reached.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/export.h"
#include "cohandle/geometry/sample_surface.h"

namespace cohandle {

enum class PrimitiveKind { Box, Cylinder, Sphere };

/// "box", "cylinder", "sphere".
COHANDLE_EXPORT std::string to_string(PrimitiveKind kind);
/// std::nullopt for an unknown name.
COHANDLE_EXPORT std::optional<PrimitiveKind> primitive_kind_from_string(const std::string& name);

struct OrientedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns: unit box axes, a rotation
  Eigen::Vector3d half_extents = Eigen::Vector3d::Ones();  ///< along each column of `axes`, > 0
};

struct Cylinder {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< midpoint of the axis segment
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   ///< unit
  double radius = 1.0;                               ///< > 0
  double length = 1.0;                               ///< > 0, cap to cap
};

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 1.0;  ///< > 0
};

/// One fitted primitive; only the member named by `kind` is meaningful.
struct Primitive {
  PrimitiveKind kind = PrimitiveKind::Box;
  OrientedBox box;
  Cylinder cylinder;
  Sphere sphere;
};

/// Distance from `p` to the primitive's surface, negative inside.
COHANDLE_EXPORT double signed_distance(const Primitive& primitive, const Eigen::Vector3d& p);

struct COHANDLE_EXPORT FitPrimitiveOptions {
  /// Share of the samples the primitive must cover, in [0.5, 1] (YK14 §4.1 uses 0.9).
  double coverage = 0.9;
  /// How far outside a sample may lie and still count as covered, as a fraction of the
  /// samples' bounding-box diagonal, in [0, 0.1].
  double tolerance = 0.01;
  /// Smallest full extent (box side, cylinder length and diameter, sphere diameter), as a
  /// fraction of the samples' bounding-box diagonal, in [1e-4, 0.5], so that a flat segment
  /// still gives a volume.
  double min_extent = 0.01;
  /// A cylinder or sphere replaces the box only when its error is lower than the box's by
  /// more than this share of the box's error, in [0, 1): the box wins ties.
  double tie_margin = 0.05;
  /// Smallest outline roundness for a cylinder (about its axis) or a sphere (about each PCA
  /// axis) to be plausible, in [0, 1]. Roundness is the ratio of the shortest to the longest
  /// outline radius of the samples projected across the axis, over 32 angular sectors: 1 for a
  /// circle, cos(π/n) for a regular n-gon (0.924 for an octagon, 0.866 for a hexagon), 0.707 for
  /// a square.
  double min_roundness = 0.9;
  /// Primitives to try, at least one, no repeats.
  std::vector<PrimitiveKind> kinds = {PrimitiveKind::Box, PrimitiveKind::Cylinder, PrimitiveKind::Sphere};

  /// False, naming the option, its value and the violated bound in `why`, when invalid.
  bool is_valid(std::string* why) const;
};

struct PrimitiveFit {
  Primitive primitive;
  /// Mean absolute distance of the samples to the primitive's surface divided by the samples'
  /// bounding-box diagonal.
  double error = 0.0;
  double coverage = 0.0;  ///< share of the samples covered (see the file comment)
  /// Whether the samples have the primitive's shape: a cylinder a round outline about its axis,
  /// a sphere near-equal PCA extents (sqrt(σ3 / σ1) >= 0.85) and a round outline about each PCA
  /// axis (see min_roundness). Always true for a box.
  bool plausible = true;
  std::string note;  ///< why it is not plausible; empty when it is
};

/// The samples the fits need: points with normals (sample_surface). Every fit throws
/// std::invalid_argument when `options` is invalid or there are fewer than 4 samples, and
/// NumericalError when the samples are degenerate (all coincident or collinear).

/// Box in the better of two frames (the world axes, or the samples' PCA axes when that lowers
/// the error by more than 0.1 %).
COHANDLE_EXPORT PrimitiveFit fit_box(const SurfaceSamples& samples, const FitPrimitiveOptions& options);
/// Cylinder whose axis is the best of the three PCA axes and the three world axes (by error
/// among the plausible ones, else among all), through the samples' centroid.
COHANDLE_EXPORT PrimitiveFit fit_cylinder(const SurfaceSamples& samples, const FitPrimitiveOptions& options);
/// Sphere: centre from the algebraic least-squares fit |p|² = 2 c·p + (r² - |c|²), radius from
/// the coverage quantile of the distances to it.
COHANDLE_EXPORT PrimitiveFit fit_sphere(const SurfaceSamples& samples, const FitPrimitiveOptions& options);

struct PrimitiveChoice {
  PrimitiveFit chosen;
  std::vector<PrimitiveFit> candidates;  ///< one per kind tried, in the order of options.kinds
};

/// Fits every kind in options.kinds and chooses: the box when it is tried, replaced by the
/// plausible cylinder or sphere of lowest error that beats it by the tie margin. Without the
/// box, the plausible candidate of lowest error, or the lowest error of all when none is
/// plausible. Throws like the fits.
COHANDLE_EXPORT PrimitiveChoice fit_primitive(const SurfaceSamples& samples, const FitPrimitiveOptions& options);

}  // namespace cohandle
