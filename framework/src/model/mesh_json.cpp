#include <nlohmann/json.hpp>

#include "cohandle/model/collection.h"
#include "cohandle/model/deform_result.h"
#include "cohandle/model/mesh.h"
#include "cohandle/model/shape.h"
#include "eigen_json.h"

namespace cohandle {

void to_json(nlohmann::json& j, const Mesh& mesh) {
  j = nlohmann::json{{"V", detail::matrix_to_json(mesh.V)}, {"F", detail::matrix_to_json(mesh.F)},
                     {"labels", mesh.labels}};
}

void from_json(const nlohmann::json& j, Mesh& mesh) {
  detail::matrix_from_json(j.at("V"), mesh.V);
  detail::matrix_from_json(j.at("F"), mesh.F);
  mesh.labels = j.value("labels", std::vector<std::string>{});
}

void to_json(nlohmann::json& j, const Frame& frame) {
  j = nlohmann::json{{"translation", detail::vec3_to_json(frame.translation)}, {"scale", frame.scale}};
}

void from_json(const nlohmann::json& j, Frame& frame) {
  frame.translation = detail::vec3_from_json(j.at("translation"));
  frame.scale = j.at("scale").get<double>();
}

void to_json(nlohmann::json& j, const Shape& shape) {
  j = nlohmann::json{{"id", shape.id}, {"source", shape.source}, {"mesh", shape.mesh}, {"frame", shape.frame}};
}

void from_json(const nlohmann::json& j, Shape& shape) {
  shape.id = j.at("id").get<std::string>();
  shape.source = j.value("source", "");
  shape.mesh = j.at("mesh").get<Mesh>();
  shape.frame = j.at("frame").get<Frame>();
}

void to_json(nlohmann::json& j, const Collection& c) {
  j = nlohmann::json{{"category", c.category}, {"shapes", c.shapes}};
  if (c.truth) j["truth"] = *c.truth;
}

void from_json(const nlohmann::json& j, Collection& c) {
  c.category = j.at("category").get<std::string>();
  c.shapes = j.at("shapes").get<std::vector<Shape>>();
  if (j.contains("truth")) {
    c.truth = j.at("truth").get<GroundTruth>();
  } else {
    c.truth.reset();
  }
}

void to_json(nlohmann::json& j, const DeformResult& r) {
  j = nlohmann::json{{"shape_id", r.shape_id},
                     {"V", detail::matrix_to_json(r.V)},
                     {"handle_residual", r.handle_residual},
                     {"energy", r.energy},
                     {"iterations", r.iterations},
                     {"converged", r.converged},
                     {"precompute_seconds", r.precompute_seconds},
                     {"solve_seconds", r.solve_seconds},
                     {"message", r.message},
                     {"tets", r.tets},
                     {"inverted_tets", r.inverted_tets},
                     {"volume_change", r.volume_change},
                     {"salient_distortion", r.salient_distortion},
                     {"factorizations", r.factorizations},
                     {"outside_vertices", r.outside_vertices}};
}

void from_json(const nlohmann::json& j, DeformResult& r) {
  r.shape_id = j.at("shape_id").get<std::string>();
  detail::matrix_from_json(j.at("V"), r.V);
  r.handle_residual = j.at("handle_residual").get<double>();
  r.energy = j.at("energy").get<double>();
  r.iterations = detail::int_from_json(j.at("iterations"));
  r.converged = j.at("converged").get<bool>();
  r.precompute_seconds = j.at("precompute_seconds").get<double>();
  r.solve_seconds = j.at("solve_seconds").get<double>();
  r.message = j.value("message", "");
  // Figures added with the volumetric deformers; absent in older files.
  r.tets = j.value("tets", 0);
  r.inverted_tets = j.value("inverted_tets", 0);
  r.volume_change = j.value("volume_change", 0.0);
  r.salient_distortion = j.value("salient_distortion", 0.0);
  r.factorizations = j.value("factorizations", 0);
  r.outside_vertices = j.value("outside_vertices", 0);
}

}  // namespace cohandle
