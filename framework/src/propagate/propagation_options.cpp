// PropagationOptions: names, validation, schema and reading from pipeline parameters.
#include "cohandle/propagate/propagation_options.h"

#include "cohandle/core/format_number.h"
#include "cohandle/error.h"

namespace cohandle {

std::string to_string(ConstraintsMode mode) {
  switch (mode) {
    case ConstraintsMode::Off: return "off";
    case ConstraintsMode::On: return "on";
    case ConstraintsMode::Ranges: return "ranges";
  }
  return "unknown";
}

ConstraintsMode constraints_mode_from_string(const std::string& name) {
  if (name == "off") return ConstraintsMode::Off;
  if (name == "on") return ConstraintsMode::On;
  if (name == "ranges") return ConstraintsMode::Ranges;
  throw InputError("unknown constraints mode '" + name + "'; expected one of: off, on, ranges");
}

bool PropagationOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  // Negated comparisons so that NaN fails them too.
  if (!(soft_sigmas > 0)) return fail("soft_sigmas is " + format_number(soft_sigmas) + ", must be > 0");
  if (!(lambda >= 0)) return fail("lambda is " + format_number(lambda) + ", must be >= 0");
  if (!(min_sigma > 0)) return fail("min_sigma is " + format_number(min_sigma) + ", must be > 0");
  if (anchor_holds != "pose" && anchor_holds != "all") return fail("anchor_holds is '" + anchor_holds + "', must be 'pose' or 'all'");
  if (seed < -1) return fail("seed is " + std::to_string(seed) + ", must be >= -1 (-1: the pipeline's seed)");
  return true;
}

ParamSchema propagation_options_schema() {
  const PropagationOptions d;
  ParamSchema s;
  s.add_enum("constraints", to_string(d.constraints), {"off", "on", "ranges"},
             "off: every DOF editable; on: fixed DOFs refused, ranged DOFs kept in range; ranges: every DOF "
             "editable, values beyond the range reported (YK14 §4.3)");
  s.add_double("soft_sigmas", d.soft_sigmas,
               "a conditional is a violated soft constraint when its z-score exceeds this", 1e-9, 1000.0, "std");
  s.add_double("lambda", d.lambda, "YK14 Eq. 6 weight of the free-form proximity term", 0.0, 1e9);
  s.add_double("min_sigma", d.min_sigma, "floor on the sigmas of weights and z-scores", 1e-15, 1e9, "DOF units");
  s.add_enum("anchor_holds", d.anchor_holds, {"pose", "all"},
             "pose: an anchor keeps its translation and rotation, its sizes are set by the statistics; all: "
             "every DOF of an anchor stays");
  s.add_int("seed", d.seed, "seed of the random entry handle of segments without edits; -1: the pipeline's seed",
            -1, {});
  return s;
}

PropagationOptions propagation_options_from_json(const nlohmann::json& j) {
  PropagationOptions o;
  o.constraints = constraints_mode_from_string(j.at("constraints").get<std::string>());
  o.soft_sigmas = j.at("soft_sigmas").get<double>();
  o.lambda = j.at("lambda").get<double>();
  o.min_sigma = j.at("min_sigma").get<double>();
  o.anchor_holds = j.value("anchor_holds", o.anchor_holds);
  o.seed = j.at("seed").get<long long>();
  std::string why;
  if (!o.is_valid(&why)) throw InputError("stages.propagation: " + why);
  return o;
}

}  // namespace cohandle
