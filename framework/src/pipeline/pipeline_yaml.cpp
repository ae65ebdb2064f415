// The resolved pipeline as YAML, and the JSON Schema of pipeline files.
#include <algorithm>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "cohandle/generate/generator.h"
#include "cohandle/learn/learn_handles.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/propagate/propagation_options.h"
#include "cohandle/version.h"

namespace cohandle {

namespace {

// Keys a reader expects first, in the order docs/pipelines.md lists them; others follow sorted.
const std::vector<std::string> kKeyOrder = {
    "version", "name",    "generate", "path",      "labels", "count",  "seed",   "density", "parameters", "collection", "stages",
    "segment", "abstract", "cluster", "propagate", "deform", "plugin", "params", "semantic", "tasks",   "output",     "dir",
    "shape",   "handle",   "set",     "silhouette", "view", "points", "space", "outline", "far_side", "edits"};

void emit(YAML::Emitter& out, const nlohmann::json& v) {
  if (v.is_object()) {
    std::vector<std::string> keys;
    for (const std::string& k : kKeyOrder) {
      if (v.contains(k)) keys.push_back(k);
    }
    for (const auto& [key, value] : v.items()) {
      if (std::find(kKeyOrder.begin(), kKeyOrder.end(), key) == kKeyOrder.end()) keys.push_back(key);
    }
    out << YAML::BeginMap;
    for (const std::string& key : keys) {
      out << YAML::Key << key << YAML::Value;
      emit(out, v.at(key));
    }
    out << YAML::EndMap;
  } else if (v.is_array()) {
    bool flat = true;
    for (const auto& e : v) flat = flat && e.is_primitive();
    out << (flat ? YAML::Flow : YAML::Block) << YAML::BeginSeq;
    for (const auto& e : v) emit(out, e);
    out << YAML::EndSeq;
  } else if (v.is_string()) {
    out << YAML::DoubleQuoted << v.get<std::string>();
  } else if (v.is_boolean()) {
    out << v.get<bool>();
  } else if (v.is_number_unsigned()) {
    out << v.get<unsigned long long>();
  } else if (v.is_number_integer()) {
    out << v.get<long long>();
  } else if (v.is_number_float()) {
    // Enough digits that reading it back gives the same double.
    out << YAML::Precision(17) << v.get<double>();
  } else {
    out << YAML::Null;
  }
}

nlohmann::json param_schema_to_json_schema(const ParamSchema& schema) {
  nlohmann::json props = nlohmann::json::object();
  for (const ParamSpec& p : schema.params) {
    nlohmann::json s;
    auto bounded = [&](nlohmann::json t) {
      if (p.min) t["minimum"] = *p.min;
      if (p.max) t["maximum"] = *p.max;
      return t;
    };
    switch (p.type) {
      case ParamType::Bool: s = {{"type", "boolean"}}; break;
      case ParamType::Int: s = bounded({{"type", "integer"}}); break;
      case ParamType::Double: s = bounded({{"type", "number"}}); break;
      case ParamType::String: s = {{"type", "string"}}; break;
      case ParamType::Enum: s = {{"type", "string"}, {"enum", p.choices}}; break;
      case ParamType::Vec3:
        s = {{"type", "array"}, {"items", bounded({{"type", "number"}})}, {"minItems", 3}, {"maxItems", 3}};
        break;
      case ParamType::List: {
        static const std::map<ParamType, const char*> names = {{ParamType::Bool, "boolean"},
                                                               {ParamType::Int, "integer"},
                                                               {ParamType::Double, "number"},
                                                               {ParamType::String, "string"}};
        auto it = names.find(p.element_type);
        s = {{"type", "array"}, {"items", bounded({{"type", it == names.end() ? "string" : it->second}})}};
        break;
      }
    }
    s["default"] = p.default_value;
    s["description"] = p.doc + (p.unit.empty() ? "" : " [" + p.unit + "]");
    props[p.name] = s;
  }
  return {{"type", "object"}, {"properties", props}, {"additionalProperties", false}};
}

}  // namespace

std::string to_yaml(const Pipeline& pipeline) {
  YAML::Emitter out;
  emit(out, to_json(pipeline));
  return std::string("# resolved by cohandle ") + version() + ": every default filled in\n" + out.c_str() + "\n";
}

nlohmann::json pipeline_json_schema(const PluginHost& host) {
  nlohmann::json stages = nlohmann::json::object();
  for (StageKind kind : {StageKind::Segment, StageKind::Abstract, StageKind::Cluster, StageKind::Propagate,
                         StageKind::Deform}) {
    nlohmann::json variants = nlohmann::json::array();
    for (const std::string& name : host.stage_names(kind)) {
      const StageInfo* info = host.find_stage(kind, name);
      variants.push_back({{"type", "object"},
                          {"description", info->description},
                          {"properties",
                           {{"plugin", {{"const", name}}},
                            {"params", param_schema_to_json_schema(info->schema)},
                            {"time_limit",
                             {{"type", "number"},
                              {"exclusiveMinimum", 0},
                              {"maximum", 1e6},
                              {"description", "seconds one call of the stage may take (docs/reliability.md)"}}}}},
                          {"required", {"plugin"}},
                          {"additionalProperties", false}});
    }
    if (variants.empty()) continue;
    stages[to_string(kind)] = {{"oneOf", variants}};
  }
  stages["seeds"] = param_schema_to_json_schema(seed_options_schema());
  stages["learn"] = param_schema_to_json_schema(learn_options_schema());
  stages["propagation"] = param_schema_to_json_schema(propagation_options_schema());
  std::vector<std::string> dofs;
  for (int k = 0; k < kDofCount; ++k) dofs.push_back(to_string(static_cast<Dof>(k)));
  const nlohmann::json set = {
      {"type", "object"},
      {"description", "DOF values: a number (absolute), a signed percentage of the current value (\"+20%\"), or a "
                      "signed offset (\"-0.05\")"},
      {"propertyNames", {{"enum", dofs}}},
      {"minProperties", 1},
      {"additionalProperties",
       {{"oneOf",
         {{{"type", "number"}},
          {{"type", "string"}, {"pattern", "^([0-9]*\\.?[0-9]+([eE][+-]?[0-9]+)?|[+-][0-9]*\\.?[0-9]+([eE][+-]?[0-9]+)?%?)$"}}}}}}};
  const nlohmann::json handle = {{"type", "string"}, {"minLength", 1},
                                 {"description", "a handle name or glob (*, ?, [...]) matched against the learned names"}};
  const nlohmann::json silhouette = {
      {"type", "object"},
      {"description", "a free-form edit (YK14 §6): the handle's outline in an orthographic view redrawn as a polyline "
                      "(docs/deformation.md, \"Silhouette edits\")"},
      {"properties",
       {{"view", {{"enum", {"side", "top", "front"}}, {"description", "side: (u, v) = (z, y); top: (z, x); front: (x, y)"}}},
        {"points",
         {{"type", "array"},
          {"minItems", 2},
          {"description", "the polyline [[u, v], ...], u strictly increasing"},
          {"items", {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 2}}}}},
        {"space", {{"enum", {"handle", "model"}}, {"default", "handle"}}},
        {"outline", {{"enum", {"upper", "lower"}}, {"default", "upper"}}},
        {"far_side", {{"enum", {"stay", "follow"}}, {"default", "stay"}}}}},
      {"required", {"view", "points"}},
      {"additionalProperties", false}};
  const nlohmann::json values_or_silhouette = {{{"required", {"set"}}}, {{"required", {"silhouette"}}}};
  auto one_edit = [&](bool edit) {
    nlohmann::json e = {{"type", "object"},
                        {"properties", {{"handle", handle}, {"set", set}}},
                        {"required", {"handle", "set"}},
                        {"additionalProperties", false}};
    if (edit) {
      e["properties"]["silhouette"] = silhouette;
      e["required"] = {"handle"};
      e["anyOf"] = values_or_silhouette;
    }
    return e;
  };
  auto task_body = [&](bool edit) {
    nlohmann::json body = {
        {"type", "object"},
        {"properties",
         {{"shape", {{"type", "string"}, {"minLength", 1}, {"description", "id of the model in the collection"}}},
          {"handle", handle},
          {"set", set},
          {"edits", {{"type", "array"}, {"minItems", 1}, {"items", one_edit(edit)}}}}},
        {"required", {"shape"}},
        {"additionalProperties", false}};
    if (edit) {
      body["properties"]["silhouette"] = silhouette;
      body["properties"]["propagate"] = {{"type", "boolean"}, {"default", true},
                                         {"description", "false: the no-propagation baseline, only the edited handles move"}};
      body["oneOf"] = {{{"required", {"handle"}}, {"anyOf", values_or_silhouette}}, {{"required", {"edits"}}}};
    }
    return body;
  };
  const nlohmann::json task = {
      {"oneOf",
       {{{"type", "object"},
         {"description", "YK14 Eq. 4: edit handles of one model; the system sets the coupled handles"},
         {"properties", {{"edit", task_body(true)}}},
         {"required", {"edit"}},
         {"additionalProperties", false}},
        {{"type", "object"},
         {"description", "YK14 Eq. 6: reconfigure one model toward the collection, with optional user values"},
         {"properties", {{"alter", task_body(false)}}},
         {"required", {"alter"}},
         {"additionalProperties", false}},
        {{"type", "object"},
         {"description", "HS19 §3: change semantic parameters (names of the top-level 'semantic:' mapping), solved as an edit"},
         {"properties",
          {{"semantic",
            {{"type", "object"},
             {"properties",
              {{"shape", {{"type", "string"}, {"minLength", 1}, {"description", "id of the model in the collection"}}},
               {"set", {{"type", "object"},
                        {"minProperties", 1},
                        {"description", "semantic parameter -> value (a number, \"+20%\" or \"-0.05\")"},
                        {"additionalProperties", set["additionalProperties"]}}}}},
             {"required", {"shape", "set"}},
             {"additionalProperties", false}}}}},
         {"required", {"semantic"}},
         {"additionalProperties", false}},
        {{"type", "object"},
         {"description", "YK14 Fig. 17: an edit of one model carried to every model of the collection through the clusters"},
         {"properties", {{"co-deform", task_body(true)}}},
         {"required", {"co-deform"}},
         {"additionalProperties", false}},
        {{"type", "object"},
         {"description", "YK14 Eq. 6, Fig. 18: one model deformed toward the statistics of another collection"},
         {"properties",
          {{"style-transfer",
            {{"type", "object"},
             {"properties",
              {{"shape", {{"type", "string"}, {"minLength", 1}, {"description", "id of the model in the collection"}}},
               {"target",
                {{"type", "object"},
                 {"properties",
                  {{"run", {{"type", "string"}, {"minLength", 1},
                            {"description", "folder of a run that learned the target collection (its handles.json)"}}}}},
                 {"required", {"run"}},
                 {"additionalProperties", false}}},
               {"transfer",
                {{"type", "string"},
                 {"enum", {"standing", "likelihood"}},
                 {"default", "standing"},
                 {"description", "standing: the model keeps its standing within its collection; likelihood: every DOF "
                                 "toward the target's most likely configuration (YK14 Eq. 6 as written)"}}}}},
             {"required", {"shape", "target"}},
             {"additionalProperties", false}}}}},
         {"required", {"style-transfer"}},
         {"additionalProperties", false}},
        {{"type", "object"},
         {"description", "HS19 §3: a component of one model replaced by the most similar of the collection, aligned"},
         {"properties",
          {{"reconstruct",
            {{"type", "object"},
             {"properties",
              {{"shape", {{"type", "string"}, {"minLength", 1}, {"description", "id of the model in the collection"}}},
               {"segment", {{"type", "string"}, {"minLength", 1}, {"description", "the component: a segment name"}}}}},
             {"required", {"shape", "segment"}},
             {"additionalProperties", false}}}}},
         {"required", {"reconstruct"}},
         {"additionalProperties", false}}}}};
  nlohmann::json distribution = {{"type", "object"},
                                 {"properties", {{"mean", {{"type", "number"}}}, {"std", {{"type", "number"}, {"minimum", 0}}}}},
                                 {"required", {"mean"}},
                                 {"additionalProperties", false}};
  nlohmann::json distributions = {
      {"type", "object"},
      {"description", "changed distributions of independent family parameters: NAME: MEAN or NAME: { mean, std }"},
      {"additionalProperties", {{"oneOf", nlohmann::json::array({{{"type", "number"}}, distribution})}}}};
  nlohmann::json generate = {
      {"type", "object"},
      {"properties",
       {{"generate", {{"type", "string"}, {"enum", family_names()}, {"description", "built-in family"}}},
        {"count", {{"type", "integer"}, {"minimum", 1}, {"maximum", 100000}, {"default", 10}}},
        {"seed", {{"type", "integer"}, {"minimum", 0}, {"default", 1}}},
        {"density", {{"type", "number"}, {"exclusiveMinimum", 0}, {"maximum", 1000}, {"default", 1.0},
                     {"description", "tessellation multiplier: 1 is about 2k vertices a model"}}},
        {"parameters", distributions}}},
      {"required", {"generate"}},
      {"additionalProperties", false}};
  nlohmann::json folder = {
      {"type", "object"},
      {"properties",
       {{"path", {{"type", "string"}, {"description", "folder of mesh files, relative to the pipeline file"}}},
        {"labels",
         {{"type", "string"},
          {"enum", {"auto", "obj-groups", "gltf-nodes", "label-files", "none"}},
          {"default", "auto"}}}}},
      {"required", {"path"}},
      {"additionalProperties", false}};
  return {
      {"$schema", "http://json-schema.org/draft-07/schema#"},
      {"title", "cohandle pipeline"},
      {"type", "object"},
      {"properties",
       {{"version", {{"const", 1}}},
        {"name", {{"type", "string"}, {"pattern", "^[A-Za-z0-9][A-Za-z0-9._-]*$"}}},
        {"seed", {{"type", "integer"}, {"minimum", 0}, {"default", 1}}},
        {"collection", {{"oneOf", {generate, folder}}}},
        {"stages", {{"type", "object"}, {"properties", stages}, {"required", {"segment"}}, {"additionalProperties", false}}},
        {"semantic",
         {{"type", "object"},
          {"description", "HS19 §3 semantic parameters: name -> \"HANDLE DOF\" (a handle name or glob, a space, a DOF)"},
          {"propertyNames", {{"pattern", "^[A-Za-z0-9][A-Za-z0-9._-]*$"}}},
          {"additionalProperties",
           {{"type", "string"}, {"pattern", "^\\s*\\S.*\\s(" + [&] {
              std::string alternatives;
              for (const std::string& d : dofs) alternatives += (alternatives.empty() ? "" : "|") + d;
              return alternatives;
            }() + ")\\s*$"}}}}},
        {"tasks", {{"type", "array"}, {"items", task}, {"description", "edits and alterations run after learning"}}},
        {"output",
         {{"type", "object"},
          {"properties",
           {{"dir", {{"type", "string"}}},
            {"segments", {{"type", "boolean"}, {"default", true}}},
            {"format", {{"type", "string"}, {"enum", {"obj", "ply", "glb"}}, {"default", "obj"}}},
            {"cache", {{"type", "string"}, {"description", "stage cache folder, or off (docs/cache.md)"}}}}},
          {"additionalProperties", false}}}}},
      {"required", {"version", "collection", "stages"}},
      {"additionalProperties", false}};
}

}  // namespace cohandle
