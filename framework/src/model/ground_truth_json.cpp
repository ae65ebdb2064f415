#include <nlohmann/json.hpp>

#include "cohandle/model/ground_truth.h"

namespace cohandle {

void to_json(nlohmann::json& j, const Coupling& c) {
  j = nlohmann::json{{"dependent", c.dependent}, {"source", c.source},       {"factor", c.factor},
                     {"offset", c.offset},       {"noise_std", c.noise_std}, {"doc", c.doc}};
}

void from_json(const nlohmann::json& j, Coupling& c) {
  j.at("dependent").get_to(c.dependent);
  j.at("source").get_to(c.source);
  j.at("factor").get_to(c.factor);
  c.offset = j.value("offset", 0.0);
  c.noise_std = j.value("noise_std", 0.0);
  c.doc = j.value("doc", std::string());
}

void to_json(nlohmann::json& j, const ModelTruth& m) {
  j = nlohmann::json{{"id", m.id}, {"parameters", m.parameters}, {"face_surface", m.face_surface}};
}

void from_json(const nlohmann::json& j, ModelTruth& m) {
  j.at("id").get_to(m.id);
  j.at("parameters").get_to(m.parameters);
  j.at("face_surface").get_to(m.face_surface);
}

void to_json(nlohmann::json& j, const GroundTruth& t) {
  j = nlohmann::json{{"family", t.family},
                     {"seed", t.seed},
                     {"surface_names", t.surface_names},
                     {"couplings", t.couplings},
                     {"models", t.models}};
}

void from_json(const nlohmann::json& j, GroundTruth& t) {
  j.at("family").get_to(t.family);
  j.at("seed").get_to(t.seed);
  j.at("surface_names").get_to(t.surface_names);
  j.at("couplings").get_to(t.couplings);
  j.at("models").get_to(t.models);
}

}  // namespace cohandle
