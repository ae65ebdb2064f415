#pragma once
// ParamSchema: the typed parameters a stage accepts, as declared by its plugin.
//
// A schema travels from a plugin to the host as JSON (see to_json below), so that the host can
// validate a whole pipeline, fill defaults, print `plugins inspect` tables and emit the JSON
// Schema of pipeline files without running any stage.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"

namespace cohandle {

enum class ParamType { Bool, Int, Double, String, Enum, List, Vec3 };

COHANDLE_EXPORT std::string to_string(ParamType type);
/// Returns std::nullopt for an unknown name.
COHANDLE_EXPORT std::optional<ParamType> param_type_from_string(const std::string& name);

struct ParamSpec {
  std::string name;               ///< YAML key, the field name of the stage's options struct
  ParamType type = ParamType::Double;
  nlohmann::json default_value;   ///< a value of `type`
  std::optional<double> min;      ///< inclusive bound (Int, Double, and List/Vec3 elements)
  std::optional<double> max;      ///< inclusive bound
  std::string unit;               ///< e.g. "deg", "fraction of bbox diagonal"; may be empty
  std::string doc;                ///< one line
  std::vector<std::string> choices;      ///< Enum only
  ParamType element_type = ParamType::Double;  ///< List only: Bool, Int, Double or String
};

struct ParamSchema {
  std::vector<ParamSpec> params;

  /// nullptr when there is no parameter of that name.
  COHANDLE_EXPORT const ParamSpec* find(const std::string& name) const;

  // Builders for plugin authors: each appends a spec and returns it for further settings.
  COHANDLE_EXPORT ParamSpec& add_bool(const std::string& name, bool def, const std::string& doc);
  COHANDLE_EXPORT ParamSpec& add_int(const std::string& name, long long def, const std::string& doc,
                                     std::optional<double> min = {}, std::optional<double> max = {},
                                     const std::string& unit = {});
  COHANDLE_EXPORT ParamSpec& add_double(const std::string& name, double def, const std::string& doc,
                                        std::optional<double> min = {}, std::optional<double> max = {},
                                        const std::string& unit = {});
  COHANDLE_EXPORT ParamSpec& add_string(const std::string& name, const std::string& def,
                                        const std::string& doc);
  COHANDLE_EXPORT ParamSpec& add_enum(const std::string& name, const std::string& def,
                                      std::vector<std::string> choices, const std::string& doc);
  COHANDLE_EXPORT ParamSpec& add_list(const std::string& name, ParamType element_type,
                                      nlohmann::json def, const std::string& doc);
  COHANDLE_EXPORT ParamSpec& add_vec3(const std::string& name, std::vector<double> def,
                                      const std::string& doc, const std::string& unit = {});

  /// Checks the schema itself (unique names, defaults of the declared type and within range,
  /// enum default among the choices). Returns false and says why in `why`.
  COHANDLE_EXPORT bool is_valid(std::string* why) const;
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const ParamSpec& spec);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, ParamSpec& spec);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const ParamSchema& schema);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, ParamSchema& schema);

}  // namespace cohandle
