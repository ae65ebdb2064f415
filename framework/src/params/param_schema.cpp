#include "cohandle/params/param_schema.h"

#include <cmath>
#include <set>

namespace cohandle {

std::string to_string(ParamType type) {
  switch (type) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::String: return "string";
    case ParamType::Enum: return "enum";
    case ParamType::List: return "list";
    case ParamType::Vec3: return "vec3";
  }
  return "unknown";
}

std::optional<ParamType> param_type_from_string(const std::string& name) {
  for (ParamType t : {ParamType::Bool, ParamType::Int, ParamType::Double, ParamType::String, ParamType::Enum,
                      ParamType::List, ParamType::Vec3}) {
    if (to_string(t) == name) return t;
  }
  return std::nullopt;
}

const ParamSpec* ParamSchema::find(const std::string& name) const {
  for (const ParamSpec& p : params) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

namespace {

ParamSpec& append(std::vector<ParamSpec>& params, ParamSpec spec) {
  params.push_back(std::move(spec));
  return params.back();
}

ParamSpec make_spec(const std::string& name, ParamType type, nlohmann::json def, const std::string& doc,
                    const std::string& unit = {}) {
  ParamSpec s;
  s.name = name;
  s.type = type;
  s.default_value = std::move(def);
  s.doc = doc;
  s.unit = unit;
  return s;
}

bool is_integer(const nlohmann::json& v) { return v.is_number_integer() || v.is_number_unsigned(); }

bool value_has_type(const nlohmann::json& v, ParamType type, ParamType element_type) {
  switch (type) {
    case ParamType::Bool: return v.is_boolean();
    case ParamType::Int: return is_integer(v);
    case ParamType::Double: return v.is_number();
    case ParamType::String:
    case ParamType::Enum: return v.is_string();
    case ParamType::Vec3:
      if (!v.is_array() || v.size() != 3) return false;
      for (const auto& e : v) {
        if (!e.is_number()) return false;
      }
      return true;
    case ParamType::List:
      if (!v.is_array()) return false;
      for (const auto& e : v) {
        if (!value_has_type(e, element_type, ParamType::Double)) return false;
      }
      return true;
  }
  return false;
}

}  // namespace

ParamSpec& ParamSchema::add_bool(const std::string& name, bool def, const std::string& doc) {
  return append(params, make_spec(name, ParamType::Bool, def, doc));
}

ParamSpec& ParamSchema::add_int(const std::string& name, long long def, const std::string& doc,
                                std::optional<double> min, std::optional<double> max, const std::string& unit) {
  ParamSpec& s = append(params, make_spec(name, ParamType::Int, def, doc, unit));
  s.min = min;
  s.max = max;
  return s;
}

ParamSpec& ParamSchema::add_double(const std::string& name, double def, const std::string& doc,
                                   std::optional<double> min, std::optional<double> max, const std::string& unit) {
  ParamSpec& s = append(params, make_spec(name, ParamType::Double, def, doc, unit));
  s.min = min;
  s.max = max;
  return s;
}

ParamSpec& ParamSchema::add_string(const std::string& name, const std::string& def, const std::string& doc) {
  return append(params, make_spec(name, ParamType::String, def, doc));
}

ParamSpec& ParamSchema::add_enum(const std::string& name, const std::string& def, std::vector<std::string> choices,
                                 const std::string& doc) {
  ParamSpec& s = append(params, make_spec(name, ParamType::Enum, def, doc));
  s.choices = std::move(choices);
  return s;
}

ParamSpec& ParamSchema::add_list(const std::string& name, ParamType element_type, nlohmann::json def,
                                 const std::string& doc) {
  ParamSpec& s =
      append(params, make_spec(name, ParamType::List, def.is_null() ? nlohmann::json::array() : std::move(def), doc));
  s.element_type = element_type;
  return s;
}

ParamSpec& ParamSchema::add_vec3(const std::string& name, std::vector<double> def, const std::string& doc,
                                 const std::string& unit) {
  return append(params, make_spec(name, ParamType::Vec3, def, doc, unit));
}

bool ParamSchema::is_valid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  std::set<std::string> seen;
  for (const ParamSpec& p : params) {
    if (p.name.empty()) return fail("a parameter has an empty name");
    if (!seen.insert(p.name).second) return fail("parameter '" + p.name + "' is declared twice");
    if (p.type == ParamType::List &&
        !(p.element_type == ParamType::Bool || p.element_type == ParamType::Int ||
          p.element_type == ParamType::Double || p.element_type == ParamType::String)) {
      return fail("parameter '" + p.name + "': list elements must be bool, int, double or string");
    }
    if (!value_has_type(p.default_value, p.type, p.element_type)) {
      return fail("parameter '" + p.name + "': default " + p.default_value.dump() + " is not a " +
                  to_string(p.type));
    }
    if (p.min && p.max && *p.min > *p.max) {
      return fail("parameter '" + p.name + "': min " + std::to_string(*p.min) + " > max " + std::to_string(*p.max));
    }
    auto check_bound = [&](const nlohmann::json& v) {
      if (!v.is_number()) return true;
      double x = v.get<double>();
      return !((p.min && x < *p.min) || (p.max && x > *p.max));
    };
    bool in_range = true;
    if (p.default_value.is_array()) {
      for (const auto& e : p.default_value) in_range = in_range && check_bound(e);
    } else {
      in_range = check_bound(p.default_value);
    }
    if (!in_range) return fail("parameter '" + p.name + "': default " + p.default_value.dump() + " is out of range");
    if (p.type == ParamType::Enum) {
      if (p.choices.empty()) return fail("parameter '" + p.name + "': an enum needs choices");
      bool found = false;
      for (const auto& c : p.choices) found = found || c == p.default_value.get<std::string>();
      if (!found) return fail("parameter '" + p.name + "': default '" + p.default_value.get<std::string>() +
                              "' is not one of its choices");
    }
  }
  return true;
}

void to_json(nlohmann::json& j, const ParamSpec& spec) {
  j = nlohmann::json{{"name", spec.name}, {"type", to_string(spec.type)}, {"default", spec.default_value},
                     {"unit", spec.unit}, {"doc", spec.doc}};
  if (spec.min) j["min"] = *spec.min;
  if (spec.max) j["max"] = *spec.max;
  if (spec.type == ParamType::Enum) j["choices"] = spec.choices;
  if (spec.type == ParamType::List) j["element_type"] = to_string(spec.element_type);
}

void from_json(const nlohmann::json& j, ParamSpec& spec) {
  spec = ParamSpec{};
  spec.name = j.at("name").get<std::string>();
  auto type = param_type_from_string(j.at("type").get<std::string>());
  if (!type) throw nlohmann::json::other_error::create(501, "unknown parameter type " + j.at("type").dump(), &j);
  spec.type = *type;
  spec.default_value = j.at("default");
  spec.unit = j.value("unit", "");
  spec.doc = j.value("doc", "");
  if (j.contains("min")) spec.min = j.at("min").get<double>();
  if (j.contains("max")) spec.max = j.at("max").get<double>();
  if (j.contains("choices")) spec.choices = j.at("choices").get<std::vector<std::string>>();
  if (j.contains("element_type")) {
    auto et = param_type_from_string(j.at("element_type").get<std::string>());
    if (!et) throw nlohmann::json::other_error::create(501, "unknown element type", &j);
    spec.element_type = *et;
  }
}

void to_json(nlohmann::json& j, const ParamSchema& schema) { j = nlohmann::json{{"params", schema.params}}; }

void from_json(const nlohmann::json& j, ParamSchema& schema) {
  schema.params = j.at("params").get<std::vector<ParamSpec>>();
}

}  // namespace cohandle
