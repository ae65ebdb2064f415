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
  if (targets != "edit-mean" && targets != "change" && targets != "mean") {
    return fail("targets is '" + targets + "', must be 'edit-mean', 'change' or 'mean'");
  }
  if (entry != "correlated" && entry != "random") return fail("entry is '" + entry + "', must be 'correlated' or 'random'");
  if (!(stay >= 0)) return fail("stay is " + format_number(stay) + ", must be >= 0");
  if (anchor_holds != "pose" && anchor_holds != "place" && anchor_holds != "all") {
    return fail("anchor_holds is '" + anchor_holds + "', must be 'pose', 'place' or 'all'");
  }
  if (edited_handle != "user-dofs" && edited_handle != "all") {
    return fail("edited_handle is '" + edited_handle + "', must be 'user-dofs' or 'all'");
  }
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
  s.add_enum("targets", d.targets, {"edit-mean", "change", "mean"},
             "what an edit's conditional terms pull a DOF to: mean, YK14 Eq. 4's conditional mean; change, its own "
             "value moved by slope times its source's change; edit-mean, the mean for conditionals of a DOF the edit "
             "sets and the change for the others");
  s.add_enum("entry", d.entry, {"correlated", "random"},
             "how handles the search from the edit does not reach are entered: correlated, strongest conditional to "
             "the edited then the constrained handles first; random, YK14's random handle per segment");
  s.add_double("stay", d.stay,
               "weight, relative to a DOF's marginal 1/sigma, holding each system-set DOF at its value before the "
               "edit; breaks the ties of Eq. 4 (0: Eq. 4 alone)",
               0.0, 1e9);
  s.add_enum("anchor_holds", d.anchor_holds, {"pose", "place", "all"},
             "pose: an anchor keeps its translation and rotation, its sizes are set by the statistics; place: it "
             "keeps tx, tz and its rotation, its height and sizes are set; all: every DOF of an anchor stays");
  s.add_enum("edited_handle", d.edited_handle, {"user-dofs", "all"},
             "user-dofs: an edited handle's DOFs the edit does not set follow the statistics; all: they stay");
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
  o.targets = j.value("targets", o.targets);
  o.entry = j.value("entry", o.entry);
  o.stay = j.value("stay", o.stay);
  o.anchor_holds = j.value("anchor_holds", o.anchor_holds);
  o.edited_handle = j.value("edited_handle", o.edited_handle);
  o.seed = j.at("seed").get<long long>();
  std::string why;
  if (!o.is_valid(&why)) throw InputError("stages.propagation: " + why);
  return o;
}

}  // namespace cohandle
