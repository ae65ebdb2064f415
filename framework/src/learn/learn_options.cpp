// LearnOptions: validation, schema and reading from pipeline parameters.
#include <sstream>

#include "cohandle/learn/learn_handles.h"

namespace cohandle {
namespace {

bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

std::string show(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

bool LearnOptions::is_valid(std::string* why) const {
  // Negated comparisons so that NaN fails them too.
  if (!(translation_std > 0)) return fail(why, "translation_std is " + show(translation_std) + ", must be > 0");
  if (!(rotation_std_deg > 0)) return fail(why, "rotation_std_deg is " + show(rotation_std_deg) + ", must be > 0");
  if (!(scale_std > 0)) return fail(why, "scale_std is " + show(scale_std) + ", must be > 0");
  if (!(family_threshold > 0 && family_threshold <= 1)) {
    return fail(why, "family_threshold is " + show(family_threshold) + ", must be in (0, 1]");
  }
  if (!(range_sigmas > 0)) return fail(why, "range_sigmas is " + show(range_sigmas) + ", must be > 0");
  if (planarity != "relative" && planarity != "printed") {
    return fail(why, "planarity is '" + planarity + "', must be 'relative' or 'printed'");
  }
  if (dof_mode != "constrained" && dof_mode != "ranged" && dof_mode != "unconstrained") {
    return fail(why, "dof_mode is '" + dof_mode + "', must be 'constrained', 'ranged' or 'unconstrained'");
  }
  if (min_shared_models < 4) return fail(why, "min_shared_models is " + std::to_string(min_shared_models) + ", must be >= 4");
  if (!(significance > 0 && significance <= 1)) {
    return fail(why, "significance is " + show(significance) + ", must be in (0, 1]");
  }
  if (!(min_correlation >= 0 && min_correlation <= 1)) {
    return fail(why, "min_correlation is " + show(min_correlation) + ", must be in [0, 1]");
  }
  if (max_conditionals_per_dof < 1) {
    return fail(why, "max_conditionals_per_dof is " + std::to_string(max_conditionals_per_dof) + ", must be >= 1");
  }
  if (condition_on != "all" && condition_on != "varying") {
    return fail(why, "condition_on is '" + condition_on + "', must be 'all' or 'varying'");
  }
  if (!(identity_tolerance >= 0 && identity_tolerance < 1)) {
    return fail(why, "identity_tolerance is " + show(identity_tolerance) + ", must be in [0, 1)");
  }
  if (!(identity_tolerance_within_segment >= 0 && identity_tolerance_within_segment < 1)) {
    return fail(why, "identity_tolerance_within_segment is " + show(identity_tolerance_within_segment) + ", must be in [0, 1)");
  }
  if (!(slab_ratio >= 0 && slab_ratio <= 1)) return fail(why, "slab_ratio is " + show(slab_ratio) + ", must be in [0, 1]");
  if (!(size_identity_agreement >= 0 && size_identity_agreement <= 1)) {
    return fail(why, "size_identity_agreement is " + show(size_identity_agreement) + ", must be in [0, 1]");
  }
  if (translation_origin != "floor" && translation_origin != "center") {
    return fail(why, "translation_origin is '" + translation_origin + "', must be 'floor' or 'center'");
  }
  if (statistics_frame != "collection" && statistics_frame != "unit") {
    return fail(why, "statistics_frame is '" + statistics_frame + "', must be 'collection' or 'unit'");
  }
  if (!(contact_distance >= 0)) return fail(why, "contact_distance is " + show(contact_distance) + ", must be >= 0");
  if (!(cubic_gain > 0 && cubic_gain <= 1)) return fail(why, "cubic_gain is " + show(cubic_gain) + ", must be in (0, 1]");
  return true;
}

ParamSchema learn_options_schema() {
  const LearnOptions d;
  ParamSchema s;
  s.add_double("translation_std", d.translation_std, "t is fixed when its std across the collection is below this",
               0.0, {}, "unit-diagonal box");
  s.add_double("rotation_std_deg", d.rotation_std_deg, "theta is fixed when its std is below this", 0.0, 180.0, "deg");
  s.add_double("scale_std", d.scale_std, "s, r, l are fixed when their std is below this share of the largest span",
               0.0, {}, "fraction of largest span");
  s.add_double("family_threshold", d.family_threshold,
               "a cluster becomes planar, spherical or cylindrical when that probability reaches this", 0.0, 1.0);
  s.add_double("range_sigmas", d.range_sigmas, "half-width of a ranged DOF's admissible range", 0.0, {}, "std");
  s.add_enum("planarity", d.planarity, {"relative", "printed"},
             "planarity score: 1 - sigma3/sigma2 (relative) or YK14's 2(l2 - l3)/(l1 + l2 + l3) (printed)");
  s.add_enum("dof_mode", d.dof_mode, {"constrained", "ranged", "unconstrained"},
             "fixed/free by threshold, every DOF ranged to mean +- range_sigmas std, or every DOF free");
  s.add_int("min_shared_models", d.min_shared_models, "models two handles must share for a conditional", 4, {},
            "models");
  s.add_double("significance", d.significance,
               "family-wise level of the test that a conditional's correlation is not chance", 0.0, 1.0);
  s.add_double("min_correlation", d.min_correlation, "conditionals with |rho| below this are dropped", 0.0, 1.0);
  s.add_bool("within_handle", d.within_handle,
             "also learn conditionals between two DOFs of one handle (YK14 pairs two handles only: false)");
  s.add_int("max_conditionals_per_dof", d.max_conditionals_per_dof,
            "strongest conditionals kept per dependent handle DOF, besides those of the relation forest", 1, {});
  s.add_enum("condition_on", d.condition_on, {"all", "varying"},
             "conditionals on every DOF with variance, or only on DOFs at or above their fixing threshold");
  s.add_double("identity_tolerance", d.identity_tolerance,
               "two DOFs with 1 - rho^2 at or below this measure one quantity (an identity, not a relation)", 0.0, 1.0);
  s.add_double("identity_tolerance_within_segment", d.identity_tolerance_within_segment,
               "the identity tolerance for two DOFs of one part", 0.0, 1.0);
  s.add_bool("mirror_identities", d.mirror_identities,
             "a DOF and the same DOF of its handle's mirror image are one quantity in the relation forest");
  s.add_bool("orientation_identities", d.orientation_identities,
             "within one part, conditionals with a rotation DOF are identities (restatements of the part's "
             "orientation) in the relation forest");
  s.add_bool("primitive_identities", d.primitive_identities,
             "the same centre or extent DOF of two planar faces of one primitive, along an axis in both their "
             "planes, is an identity in the relation forest");
  s.add_bool("skip_normal_spans", d.skip_normal_spans,
             "a planar handle's span along the world axis of its normal (its thickness, non-zero only through "
             "its small turns) is left out of the relation forest");
  s.add_bool("skip_normal_centres", d.skip_normal_centres,
             "a planar handle's centre along the world axis of its normal (its box's centre plus or minus half "
             "its extent) is left out of the relation forest");
  s.add_double("slab_ratio", d.slab_ratio,
               "a planar handle's smallest span below this share of its largest (a thin part's thickness) is left "
               "out of the relation forest (0: off)",
               0.0, 1.0);
  s.add_bool("skip_turned_spans", d.skip_turned_spans,
             "a planar handle turned within its plane (its angle about its normal off the axes) has its in-plane "
             "spans, each a mixture of its length and width, left out of the relation forest");
  s.add_bool("cross_axis_placements_last", d.cross_axis_placements_last,
             "relations between two parts that pair a centre along one axis with a centre, span or angle along "
             "another enter the relation forest, and its ranking, after every other statistic");
  s.add_bool("placements_last", d.placements_last,
             "every relation with a centre on either side enters the relation forest, and its ranking, after the "
             "relations between sizes and angles");
  s.add_double("size_identity_agreement", d.size_identity_agreement,
               "between two parts, two comparable sizes are one quantity in the relation forest only when their "
               "means agree within this share (1: no such test)",
               0.0, 1.0);
  s.add_enum("statistics_frame", d.statistics_frame, {"collection", "unit"},
             "length DOFs in the collection's frame (sizes comparable across models) or in each model's unit box");
  s.add_enum("translation_origin", d.translation_origin, {"floor", "center"},
             "ty measured from the model's lowest point (floor) or from its bounding box's centre");
  s.add_double("contact_distance", d.contact_distance, "surfaces closer than this touch", 0.0, {},
               "unit-diagonal box");
  s.add_double("cubic_gain", d.cubic_gain,
               "a free-form patch is cubic when that scales the quadratic's rms by at most this", 0.0, 1.0);
  return s;
}

LearnOptions learn_options_from_json(const nlohmann::json& params) {
  LearnOptions o;
  o.translation_std = params.value("translation_std", o.translation_std);
  o.rotation_std_deg = params.value("rotation_std_deg", o.rotation_std_deg);
  o.scale_std = params.value("scale_std", o.scale_std);
  o.family_threshold = params.value("family_threshold", o.family_threshold);
  o.range_sigmas = params.value("range_sigmas", o.range_sigmas);
  o.planarity = params.value("planarity", o.planarity);
  o.dof_mode = params.value("dof_mode", o.dof_mode);
  o.min_shared_models = params.value("min_shared_models", o.min_shared_models);
  o.min_correlation = params.value("min_correlation", o.min_correlation);
  o.significance = params.value("significance", o.significance);
  o.max_conditionals_per_dof = params.value("max_conditionals_per_dof", o.max_conditionals_per_dof);
  o.condition_on = params.value("condition_on", o.condition_on);
  o.identity_tolerance = params.value("identity_tolerance", o.identity_tolerance);
  o.identity_tolerance_within_segment =
      params.value("identity_tolerance_within_segment", o.identity_tolerance_within_segment);
  o.statistics_frame = params.value("statistics_frame", o.statistics_frame);
  o.within_handle = params.value("within_handle", o.within_handle);
  o.mirror_identities = params.value("mirror_identities", o.mirror_identities);
  o.orientation_identities = params.value("orientation_identities", o.orientation_identities);
  o.primitive_identities = params.value("primitive_identities", o.primitive_identities);
  o.skip_normal_spans = params.value("skip_normal_spans", o.skip_normal_spans);
  o.skip_normal_centres = params.value("skip_normal_centres", o.skip_normal_centres);
  o.slab_ratio = params.value("slab_ratio", o.slab_ratio);
  o.skip_turned_spans = params.value("skip_turned_spans", o.skip_turned_spans);
  o.cross_axis_placements_last = params.value("cross_axis_placements_last", o.cross_axis_placements_last);
  o.placements_last = params.value("placements_last", o.placements_last);
  o.size_identity_agreement = params.value("size_identity_agreement", o.size_identity_agreement);
  o.translation_origin = params.value("translation_origin", o.translation_origin);
  o.contact_distance = params.value("contact_distance", o.contact_distance);
  o.cubic_gain = params.value("cubic_gain", o.cubic_gain);
  return o;
}

}  // namespace cohandle
