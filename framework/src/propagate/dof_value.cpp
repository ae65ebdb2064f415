// DOF values as users write them: numbers, signed percentages, signed offsets.
#include "cohandle/propagate/dof_value.h"

#include <cmath>
#include <cstdlib>

#include "cohandle/core/format_number.h"
#include "cohandle/error.h"

namespace cohandle {

namespace {

// The whole of `text` as a finite number, else false.
bool parse_number(const std::string& text, double* out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  // strtod reads "inf", "nan" and hexadecimal; only decimal numbers are values here.
  if (text.find_first_of("xXnN") != std::string::npos) return false;
  *out = v;
  return true;
}

std::string forms(Dof dof) {
  return "a value of " + to_string(dof) +
         " is a number (0.3), a signed percentage of the current value (\"+20%\", \"-5%\") or a signed offset "
         "(\"+0.05\", \"-0.05\")";
}

}  // namespace

DofTarget parse_dof_target(Dof dof, const nlohmann::json& value) {
  DofTarget t;
  t.dof = dof;
  if (value.is_number()) {
    t.value = value.get<double>();
    if (!std::isfinite(t.value)) throw InputError(forms(dof) + "; got a non-finite number");
    return t;
  }
  if (!value.is_string()) throw InputError(forms(dof) + "; got " + value.dump());
  const std::string text = value.get<std::string>();
  const bool signed_text = !text.empty() && (text.front() == '+' || text.front() == '-');
  if (!text.empty() && text.back() == '%') {
    double percent = 0;
    if (!signed_text || !parse_number(text.substr(0, text.size() - 1), &percent)) {
      throw InputError(forms(dof) + "; got '" + text + "'" +
                       (signed_text ? "" : " (a percentage needs its sign: \"+" + text + "\" or \"-" + text + "\")"));
    }
    t.value = percent / 100.0;
    t.relative = true;
    return t;
  }
  double v = 0;
  if (!parse_number(text, &v)) throw InputError(forms(dof) + "; got '" + text + "'");
  t.value = v;
  t.offset = signed_text;
  return t;
}

std::string format_dof_target(const DofTarget& t) {
  auto sign = [](double v) { return v < 0 ? std::string("-") : std::string("+"); };
  if (t.relative) return sign(t.value) + format_number(std::abs(t.value) * 100.0) + "%";
  if (t.offset) return sign(t.value) + format_number(std::abs(t.value));
  return format_number(t.value);
}

double resolve_dof_target(const DofTarget& t, double current) {
  if (t.relative) return current * (1.0 + t.value);
  if (t.offset) return current + t.value;
  return t.value;
}

}  // namespace cohandle
