#pragma once
// GroundTruth: what the built-in generator knows about the models it made.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"

namespace cohandle {

/// A documented coupling between two family parameters: dependent ≈ factor * source + offset,
/// sampled with Gaussian noise of standard deviation `noise_std` (in the dependent's unit).
struct Coupling {
  std::string dependent;
  std::string source;
  double factor = 1.0;
  double offset = 0.0;
  double noise_std = 0.0;
  std::string doc;
};

struct ModelTruth {
  std::string id;
  std::map<std::string, double> parameters;  ///< every family parameter of this model
  std::vector<int> face_surface;             ///< #F ground-truth surface id per face
};

struct GroundTruth {
  std::string family;
  unsigned long long seed = 0;
  std::vector<std::string> surface_names;  ///< id -> name, e.g. "wheel-front-left:outer-cap"
  std::vector<Coupling> couplings;
  std::vector<ModelTruth> models;
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const Coupling& c);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Coupling& c);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const ModelTruth& m);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, ModelTruth& m);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const GroundTruth& t);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, GroundTruth& t);

}  // namespace cohandle
