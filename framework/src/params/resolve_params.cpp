#include "cohandle/core/format_number.h"
#include "cohandle/params/resolve_params.h"

#include <algorithm>
#include <cmath>

namespace cohandle {

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t k = 0; k <= b.size(); ++k) row[k] = k;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t k = 1; k <= b.size(); ++k) {
      std::size_t above = row[k];
      row[k] = std::min({row[k] + 1, row[k - 1] + 1, diagonal + (a[i - 1] == b[k - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string describe(const nlohmann::json& v) {
  if (v.is_string()) return "'" + v.get<std::string>() + "'";
  return v.dump();
}

std::string bounds_text(const ParamSpec& spec) {
  if (spec.min && spec.max) return "[" + format_number(*spec.min) + ", " + format_number(*spec.max) + "]";
  if (spec.min) return ">= " + format_number(*spec.min);
  if (spec.max) return "<= " + format_number(*spec.max);
  return "";
}

bool is_integral(const nlohmann::json& v) { return v.is_number_integer() || v.is_number_unsigned(); }

// Converts one scalar to `type`; returns false with a message when it is not one.
bool convert_scalar(const ParamSpec& spec, ParamType type, const nlohmann::json& in, nlohmann::json* out,
                    std::string* why) {
  switch (type) {
    case ParamType::Bool:
      if (!in.is_boolean()) {
        *why = "expected true or false, got " + describe(in);
        return false;
      }
      *out = in;
      return true;
    case ParamType::Int:
      if (!is_integral(in)) {
        *why = "expected an integer, got " + describe(in);
        return false;
      }
      *out = in.get<long long>();
      break;
    case ParamType::Double:
      if (!in.is_number() || !std::isfinite(in.get<double>())) {
        *why = "expected a number, got " + describe(in);
        return false;
      }
      *out = in.get<double>();
      break;
    case ParamType::String:
      if (in.is_string()) {
        *out = in;
      } else if (in.is_number() || in.is_boolean()) {
        *out = in.dump();  // an unquoted YAML scalar such as 2024 or yes meant as text
      } else {
        *why = "expected a string, got " + describe(in);
        return false;
      }
      return true;
    case ParamType::Enum: {
      std::string s = in.is_string() ? in.get<std::string>() : in.dump();
      if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end()) {
        std::string list;
        for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
        *why = "'" + s + "' is not one of: " + list + did_you_mean(s, spec.choices);
        return false;
      }
      *out = s;
      return true;
    }
    default:
      *why = "internal: not a scalar type";
      return false;
  }
  double x = out->get<double>();
  if ((spec.min && x < *spec.min) || (spec.max && x > *spec.max)) {
    *why = "value " + describe(in) + " is out of range " + bounds_text(spec);
    return false;
  }
  return true;
}

}  // namespace

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string m = closest_match(word, candidates);
  return m.empty() ? std::string() : " (did you mean '" + m + "'?)";
}

nlohmann::json resolve_params(const ParamSchema& schema, const nlohmann::json& values,
                              std::vector<ParamIssue>* issues) {
  nlohmann::json resolved = nlohmann::json::object();
  for (const ParamSpec& spec : schema.params) resolved[spec.name] = spec.default_value;
  if (values.is_null()) return resolved;
  if (!values.is_object()) {
    issues->push_back({"", "expected a mapping of parameter names to values, got " + describe(values)});
    return resolved;
  }
  std::vector<std::string> names;
  for (const ParamSpec& spec : schema.params) names.push_back(spec.name);

  for (const auto& [key, value] : values.items()) {
    const ParamSpec* spec = schema.find(key);
    if (spec == nullptr) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      issues->push_back({key, "unknown parameter" + did_you_mean(key, names) +
                                  (known.empty() ? "; this stage takes no parameters" : "; valid: " + known)});
      continue;
    }
    std::string why;
    nlohmann::json converted;
    if (spec->type == ParamType::List || spec->type == ParamType::Vec3) {
      if (!value.is_array()) {
        issues->push_back({key, std::string("expected a list") +
                                    (spec->type == ParamType::Vec3 ? " [x, y, z]" : "") + ", got " + describe(value)});
        continue;
      }
      if (spec->type == ParamType::Vec3 && value.size() != 3) {
        issues->push_back({key, "expected 3 numbers [x, y, z], got " + std::to_string(value.size())});
        continue;
      }
      ParamType element = spec->type == ParamType::Vec3 ? ParamType::Double : spec->element_type;
      converted = nlohmann::json::array();
      bool ok = true;
      for (std::size_t i = 0; i < value.size(); ++i) {
        nlohmann::json e;
        if (!convert_scalar(*spec, element, value[i], &e, &why)) {
          issues->push_back({key + "[" + std::to_string(i) + "]", why});
          ok = false;
        }
        converted.push_back(e);
      }
      if (!ok) continue;
    } else if (!convert_scalar(*spec, spec->type, value, &converted, &why)) {
      issues->push_back({key, why});
      continue;
    }
    resolved[key] = converted;
  }
  return resolved;
}

}  // namespace cohandle
