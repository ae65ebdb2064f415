#include "cohandle/generate/generator.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/params/resolve_params.h"
#include "family_definition.h"
#include "random_stream.h"

namespace cohandle {

using generate_internal::family_definition;
using generate_internal::FamilyDefinition;

namespace {

const Coupling* coupling_of(const FamilyInfo& info, const std::string& dependent) {
  for (const Coupling& c : info.couplings) {
    if (c.dependent == dependent) return &c;
  }
  return nullptr;
}

std::string shape_id(const std::string& singular, std::size_t index, std::size_t count) {
  std::size_t digits = 2;
  for (std::size_t largest = count - 1; largest >= 100; largest /= 10) ++digits;
  std::string number = std::to_string(index);
  return singular + "-" + std::string(digits > number.size() ? digits - number.size() : 0, '0') + number;
}

}  // namespace

std::vector<std::string> family_names() {
  std::vector<std::string> names;
  for (const FamilyDefinition* d : {&generate_internal::airplane_family(), &generate_internal::bicycle_family(),
                                    &generate_internal::car_family(), &generate_internal::scooter_family()}) {
    names.push_back(d->info.name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

const FamilyInfo& family_info(const std::string& family) { return family_definition(family).info; }

bool GenerateOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  const std::vector<std::string> names = family_names();
  if (std::find(names.begin(), names.end(), family) == names.end()) {
    std::string known;
    for (const std::string& name : names) known += (known.empty() ? "" : ", ") + name;
    return fail("family: unknown family '" + family + "'" + did_you_mean(family, names) + " (known families: " + known + ")");
  }
  if (count < 1) return fail("count: must be >= 1, got " + std::to_string(count));
  const FamilyInfo& info = family_info(family);
  for (const auto& entry : distributions) {
    const std::string& name = entry.first;
    const ParameterDistribution& d = entry.second;
    const bool known = std::any_of(info.parameters.begin(), info.parameters.end(),
                                   [&](const FamilyParameter& p) { return p.name == name && !coupling_of(info, p.name); });
    if (!known) return fail("distributions: '" + name + "' is not an independent parameter of " + family);
    if (!std::isfinite(d.mean) || !std::isfinite(d.std) || d.std < 0 || !(d.min <= d.max)) {
      return fail("distributions: '" + name + "' needs a finite mean, std >= 0 and min <= max");
    }
  }
  if (!std::isfinite(density) || density <= 0.0 || density > 1000.0) {
    return fail("density: must be in (0, 1000], got " + std::to_string(density));
  }
  return true;
}

ParameterDistribution changed_distribution(const std::string& family, const std::string& parameter, double mean,
                                           double std) {
  const FamilyInfo& info = family_info(family);
  std::string independent;
  for (const FamilyParameter& p : info.parameters) {
    if (coupling_of(info, p.name) == nullptr) independent += (independent.empty() ? "" : ", ") + p.name;
  }
  const auto it = std::find_if(info.parameters.begin(), info.parameters.end(),
                               [&](const FamilyParameter& p) { return p.name == parameter; });
  if (it == info.parameters.end()) {
    throw InputError("unknown parameter '" + parameter + "' of family '" + family + "' (its independent parameters: " +
                     independent + ")");
  }
  if (const Coupling* c = coupling_of(info, parameter)) {
    throw InputError("parameter '" + parameter + "' of family '" + family + "' follows '" + c->source +
                     "' through a coupling, so its distribution cannot be set; change '" + c->source +
                     "' instead (independent parameters: " + independent + ")");
  }
  if (!std::isfinite(mean) || !std::isfinite(std)) {
    throw InputError("parameter '" + parameter + "': mean and std must be finite numbers");
  }
  ParameterDistribution d;
  d.mean = mean;
  d.std = std >= 0.0 ? std : it->std;
  d.min = it->min;
  d.max = it->max;
  if (it->unit == "flag") {
    if (mean < 0.0 || mean > 1.0) {
      throw InputError("parameter '" + parameter + "' is a flag: its mean is a probability in [0, 1], got " +
                       std::to_string(mean));
    }
    return d;
  }
  d.min = std::min(d.min, mean - 3.0 * d.std);
  d.max = std::max(d.max, mean + 3.0 * d.std);
  if (it->unit == "m" || it->unit == "1") {
    if (!(mean > 0.0)) {
      throw InputError("parameter '" + parameter + "' is a length or ratio: its mean must be positive, got " +
                       std::to_string(mean));
    }
    // A length or ratio of zero would collapse its part.
    d.min = std::max(d.min, std::min(it->min, 0.25 * mean));
  }
  return d;
}

std::map<std::string, double> sample_parameters(const std::string& family, unsigned long long seed, std::size_t index) {
  return sample_parameters(family, seed, index, {});
}

std::map<std::string, double> sample_parameters(const std::string& family, unsigned long long seed, std::size_t index,
                                                const std::map<std::string, ParameterDistribution>& distributions) {
  const FamilyInfo& info = family_info(family);
  generate_internal::RandomStream random(seed, index);
  std::map<std::string, double> values;
  // The clamp bounds of changed parameters and of the dependents that follow them.
  std::map<std::string, std::pair<double, double>> bounds;
  for (const FamilyParameter& p : info.parameters) {
    double v = 0.0;
    const auto changed = distributions.find(p.name);
    const double mean = changed != distributions.end() ? changed->second.mean : p.mean;
    const double std = changed != distributions.end() ? changed->second.std : p.std;
    double lo = changed != distributions.end() ? changed->second.min : p.min;
    double hi = changed != distributions.end() ? changed->second.max : p.max;
    const Coupling* c = coupling_of(info, p.name);
    if (c != nullptr && bounds.count(c->source) != 0) {
      // A dependent of a changed distribution: its bounds follow its source's, so that the
      // coupling still holds where the source now goes.
      const auto [src_lo, src_hi] = bounds.at(c->source);
      const double a = c->factor * src_lo + c->offset, b = c->factor * src_hi + c->offset;
      lo = std::min(lo, std::min(a, b) - 3.0 * c->noise_std);
      hi = std::max(hi, std::max(a, b) + 3.0 * c->noise_std);
      if (p.unit == "m" || p.unit == "1") lo = std::max(lo, std::min(p.min, 0.25 * (a + b) / 2));
      bounds[p.name] = {lo, hi};
    } else if (changed != distributions.end()) {
      bounds[p.name] = {lo, hi};
    }
    if (c != nullptr) {
      v = c->factor * values.at(c->source) + c->offset + c->noise_std * random.normal();
    } else if (p.unit == "flag") {
      v = random.uniform() < mean ? 1.0 : 0.0;
    } else {
      v = mean + std * random.normal();
    }
    v = std::clamp(v, lo, hi);
    if (p.unit == "count") v = std::round(v);
    values[p.name] = v;
  }
  return values;
}

Mesh build_model(const std::string& family, const std::map<std::string, double>& parameters, double density,
                 std::vector<int>* face_surface) {
  const FamilyDefinition& d = family_definition(family);
  if (!std::isfinite(density) || density <= 0.0) {
    throw InputError("density must be positive and finite, got " + std::to_string(density));
  }
  const generate_internal::ParameterReader reader(d.info.name, parameters);
  for (const FamilyParameter& p : d.info.parameters) {
    // Lengths and ratios of zero would collapse primitives into degenerate triangles.
    if ((p.unit == "m" || p.unit == "1") && reader[p.name] <= 0.0) {
      throw InputError("parameter '" + p.name + "' of family '" + family + "' must be positive, got " +
                       std::to_string(reader[p.name]));
    }
  }
  generate_internal::MeshAssembler assembler(d.surface_names);
  d.build(reader, density, assembler);
  return assembler.finish(face_surface);
}

std::map<std::string, double> rebuild_parameters(const std::string& family,
                                                 const std::map<std::string, double>& original,
                                                 const std::map<std::string, double>& changed) {
  const FamilyInfo& info = family_info(family);
  std::map<std::string, double> values;
  for (const FamilyParameter& p : info.parameters) {
    auto it = original.find(p.name);
    if (it == original.end()) {
      throw InputError("original parameters of family '" + family + "' lack '" + p.name + "'");
    }
    values[p.name] = it->second;
  }
  std::set<std::string> moved;
  for (const auto& [name, value] : changed) {
    if (values.count(name) == 0) {
      std::string known;
      for (const FamilyParameter& p : info.parameters) known += (known.empty() ? "" : ", ") + p.name;
      throw InputError("unknown parameter '" + name + "' for family '" + family + "' (known: " + known + ")");
    }
    values[name] = value;
    moved.insert(name);
  }
  // Sources precede their dependents in declaration order, so one pass follows chains.
  for (const FamilyParameter& p : info.parameters) {
    const Coupling* c = coupling_of(info, p.name);
    if (c == nullptr || changed.count(p.name) != 0 || moved.count(c->source) == 0) continue;
    values[p.name] = c->factor * values[c->source] + c->offset;
    moved.insert(p.name);
  }
  return values;
}

Collection generate_collection(const GenerateOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError("generate: " + why);
  const FamilyDefinition& d = family_definition(options.family);
  const std::size_t count = static_cast<std::size_t>(options.count);

  Collection collection;
  collection.category = d.info.name;
  collection.shapes.resize(count);
  GroundTruth truth;
  truth.family = d.info.name;
  truth.seed = options.seed;
  truth.surface_names = d.surface_names;
  truth.couplings = d.info.couplings;
  truth.models.resize(count);

  parallel_for(count, options.threads, [&](std::size_t i) {
    ModelTruth& model = truth.models[i];
    model.id = shape_id(d.singular, i, count);
    model.parameters = sample_parameters(d.info.name, options.seed, i, options.distributions);
    Shape& shape = collection.shapes[i];
    shape.id = model.id;
    shape.source = "generated:" + d.info.name;
    shape.mesh = build_model(d.info.name, model.parameters, options.density, &model.face_surface);
    shape.frame = normalize(shape.mesh);
  });
  collection.truth = std::move(truth);
  return collection;
}

void write_generated_collection(const Collection& collection, const std::string& folder) {
  namespace fs = std::filesystem;
  if (!collection.truth) throw InputError("the collection has no ground truth (it was not generated)", {folder});
  std::error_code error;
  if (fs::exists(folder, error)) {
    if (!fs::is_directory(folder, error)) throw InputError("output folder is a file, not a folder", {folder});
    if (!fs::is_empty(folder, error)) {
      throw InputError("output folder is not empty; choose a new folder or empty this one", {folder});
    }
  } else if (!fs::create_directories(folder, error)) {
    throw InputError("cannot create the output folder: " + error.message(), {folder});
  }
  const GroundTruth& truth = *collection.truth;
  if (truth.models.size() != collection.shapes.size()) {
    throw InputError("ground truth has " + std::to_string(truth.models.size()) + " models but the collection " +
                         std::to_string(collection.shapes.size()) + " shapes",
                     {folder});
  }
  for (const Shape& shape : collection.shapes) {
    Mesh original = shape.mesh;
    original.V = to_original(shape.mesh.V, shape.frame);
    write_obj((fs::path(folder) / (shape.id + ".obj")).string(), original);
  }
  // ordered_json keeps the documented key order in the file.
  nlohmann::ordered_json j;
  j["family"] = truth.family;
  j["seed"] = truth.seed;
  j["surface_names"] = truth.surface_names;
  j["couplings"] = nlohmann::ordered_json::array();
  for (const Coupling& c : truth.couplings) {
    nlohmann::ordered_json cj;
    cj["dependent"] = c.dependent;
    cj["source"] = c.source;
    cj["factor"] = c.factor;
    cj["offset"] = c.offset;
    cj["noise_std"] = c.noise_std;
    cj["doc"] = c.doc;
    j["couplings"].push_back(std::move(cj));
  }
  j["models"] = nlohmann::ordered_json::array();
  for (const ModelTruth& m : truth.models) {
    nlohmann::ordered_json mj;
    mj["id"] = m.id;
    mj["parameters"] = nlohmann::ordered_json::object();
    for (const auto& [name, value] : m.parameters) mj["parameters"][name] = value;
    mj["face_surface"] = m.face_surface;
    j["models"].push_back(std::move(mj));
  }
  const std::string path = (fs::path(folder) / "truth.json").string();
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError("cannot open for writing", {path});
  out << j.dump(2) << '\n';
  out.flush();
  if (!out) throw InputError("write failed (disk full?)", {path});
}

}  // namespace cohandle
