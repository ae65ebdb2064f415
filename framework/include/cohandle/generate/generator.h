#pragma once
// The built-in generator of man-made model families with ground truth.
//
// Each family (cars, airplanes, scooters, bicycles) has named parameters sampled from
// documented distributions, with documented couplings between them (e.g. wheel-housing radius
// ≈ 1.15 × wheel radius). A model is built from a full parameter set; every face knows its
// ground-truth surface (the same id for corresponding surfaces across the family). Same seed,
// same bytes.
#include <map>
#include <string>
#include <vector>

#include "cohandle/model/collection.h"
#include "cohandle/model/handle_model.h"

namespace cohandle {

struct FamilyParameter {
  std::string name;  ///< e.g. "wheel_radius"
  double mean = 0.0;
  double std = 0.0;
  double min = 0.0;  ///< samples are clamped into [min, max]
  double max = 0.0;
  std::string unit;  ///< "m", "count", "flag" ...
  std::string doc;
};

/// Where a family parameter shows in the geometry: the ground-truth surfaces
/// (GroundTruth::surface_names) on which the handle DOFs `dofs` (docs/learning.md) change with
/// the parameter, other parameters held fixed. Used to score learned conditionals against the
/// couplings (learn/coupling_recall.h).
struct ParameterWitness {
  std::string parameter;              ///< a FamilyParameter name
  std::vector<std::string> surfaces;  ///< "<part>:<tag>" names from the family's surface table
  std::vector<Dof> dofs;              ///< e.g. r and sy of a wheel tread for the wheel radius
  std::string doc;                    ///< why these DOFs follow the parameter
};

struct FamilyInfo {
  std::string name;
  std::string description;
  std::vector<FamilyParameter> parameters;  ///< independent ones and coupled ones alike
  std::vector<Coupling> couplings;          ///< dependent parameters and how they follow
  /// At least the source and dependent of every coupling; a parameter may have several entries
  /// (different surfaces witness it through different DOFs).
  std::vector<ParameterWitness> witnesses;
};

/// The family names, sorted.
COHANDLE_EXPORT std::vector<std::string> family_names();
/// Throws InputError naming the known families when `family` is unknown.
COHANDLE_EXPORT const FamilyInfo& family_info(const std::string& family);

/// A changed distribution for one independent parameter of a family (a "style" of the
/// collection, e.g. cars with bigger wheels): samples are drawn from N(mean, std) instead of the
/// family's own, then clamped into [min, max] as usual (docs/generator.md, "Changed distributions").
struct ParameterDistribution {
  double mean = 0.0;
  double std = 0.0;  ///< >= 0
  double min = 0.0;  ///< the clamp; the family's own bounds unless set
  double max = 0.0;
};

/// The family's distribution of `parameter` with `mean` and, when `std` >= 0, `std` replaced;
/// min and max widen to keep the mean ± 3 std inside (and stay positive for lengths). Throws
/// InputError naming the family's independent parameters for an unknown parameter, a coupled
/// one (its distribution follows its source: change the source), a flag whose mean is outside
/// [0, 1], or a non-finite value.
COHANDLE_EXPORT ParameterDistribution changed_distribution(const std::string& family, const std::string& parameter,
                                                           double mean, double std = -1.0);

struct COHANDLE_EXPORT GenerateOptions {
  std::string family = "cars";
  int count = 10;               ///< models to make, >= 1
  unsigned long long seed = 1;  ///< same seed, same models
  double density = 1.0;         ///< tessellation multiplier in (0, 1000]: 1 ≈ 2k vertices a model, 100 ≈ 200k
  int threads = 0;              ///< <= 0: all cores; results do not depend on it
  /// Changed distributions of independent parameters (from changed_distribution); empty: the
  /// family's own. Dependents follow their sources through the couplings as always.
  std::map<std::string, ParameterDistribution> distributions;
  bool is_valid(std::string* why) const;
};

/// Samples `count` models. Shape ids are "<family-singular>-NN" (e.g. "car-03"); shapes are in
/// the normalised frame; the collection's truth holds parameters, per-face surface ids and the
/// couplings. Throws InputError for invalid options.
COHANDLE_EXPORT Collection generate_collection(const GenerateOptions& options);

/// The parameters of model `index` of the collection made with `seed`: independent ones from
/// normals clamped into [min, max] (flags Bernoulli(mean), counts rounded), then dependents from
/// their coupling. Depends only on (family, seed, index). Throws InputError for an unknown family.
COHANDLE_EXPORT std::map<std::string, double> sample_parameters(const std::string& family, unsigned long long seed,
                                                                std::size_t index);
/// The same with changed distributions for some independent parameters (GenerateOptions::
/// distributions); the random stream is the same, so an empty map gives the same models.
COHANDLE_EXPORT std::map<std::string, double> sample_parameters(
    const std::string& family, unsigned long long seed, std::size_t index,
    const std::map<std::string, ParameterDistribution>& distributions);

/// Builds one model from a full parameter set (as found in ModelTruth::parameters). The mesh is
/// in family units (metres), not normalised; `face_surface` (may be null) receives #F ids into
/// the family's surface table. Throws InputError for missing, non-finite or non-positive length (m)
/// or ratio (unit "1") parameters and for a density that is not positive.
COHANDLE_EXPORT Mesh build_model(const std::string& family, const std::map<std::string, double>& parameters,
                                 double density, std::vector<int>* face_surface);

/// The parameters of a rebuilt model: `original` with `changed` applied and every parameter
/// coupled to a changed one moved to its conditional mean given the new value (noise-free).
/// Throws InputError for unknown parameter names.
COHANDLE_EXPORT std::map<std::string, double> rebuild_parameters(
    const std::string& family, const std::map<std::string, double>& original,
    const std::map<std::string, double>& changed);

/// Writes one OBJ per model (groups = part labels, original units) and `truth.json` into
/// `folder`, which must not exist yet or be empty. Throws InputError.
COHANDLE_EXPORT void write_generated_collection(const Collection& collection, const std::string& folder);

}  // namespace cohandle
