// JSON for the learned-model types: segmentation, surfaces, abstraction, clustering, handle
// model, edits and plans.
#include <nlohmann/json.hpp>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/clustering.h"
#include "cohandle/model/edit.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/model/surface.h"
#include "eigen_json.h"

namespace cohandle {

void to_json(nlohmann::json& j, const ShapeSegmentation& s) {
  j = nlohmann::json{{"shape_id", s.shape_id}, {"face_segment", s.face_segment}};
}
void from_json(const nlohmann::json& j, ShapeSegmentation& s) {
  s.shape_id = j.at("shape_id").get<std::string>();
  s.face_segment = detail::ints_from_json(j.at("face_segment"));
}

void to_json(nlohmann::json& j, const Segmentation& s) {
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& [a, b] : s.symmetric_pairs) pairs.push_back({a, b});
  j = nlohmann::json{{"segment_names", s.segment_names}, {"shapes", s.shapes}, {"symmetric_pairs", pairs}};
}
void from_json(const nlohmann::json& j, Segmentation& s) {
  s.segment_names = j.at("segment_names").get<std::vector<std::string>>();
  s.shapes = j.at("shapes").get<std::vector<ShapeSegmentation>>();
  s.symmetric_pairs.clear();
  for (const auto& p : j.value("symmetric_pairs", nlohmann::json::array())) {
    s.symmetric_pairs.emplace_back(detail::int_from_json(p.at(0)), detail::int_from_json(p.at(1)));
  }
}

void to_json(nlohmann::json& j, const Surface& s) {
  j = nlohmann::json{{"name", s.name},
                     {"segment", s.segment},
                     {"family", to_string(s.family)},
                     {"parameters", s.parameters},
                     {"faces", s.faces},
                     {"primitive", s.primitive},
                     {"support_faces", s.support_faces},
                     {"samples", detail::matrix_to_json(s.samples)},
                     {"area", s.area},
                     {"normal", detail::vec3_to_json(s.normal)},
                     {"centroid", detail::vec3_to_json(s.centroid)},
                     {"pca_frame", detail::matrix_to_json(s.pca_frame)}};
}
void from_json(const nlohmann::json& j, Surface& s) {
  s.name = j.at("name").get<std::string>();
  s.segment = detail::int_from_json(j.at("segment"));
  s.family = surface_family_from_string(j.at("family").get<std::string>());
  s.parameters = j.at("parameters").get<std::vector<double>>();
  s.faces = detail::ints_from_json(j.at("faces"));
  s.primitive = j.value("primitive", "");
  s.support_faces = j.value("support_faces", std::vector<int>{});
  detail::matrix_from_json(j.at("samples"), s.samples);
  s.area = j.at("area").get<double>();
  s.normal = detail::vec3_from_json(j.at("normal"));
  s.centroid = detail::vec3_from_json(j.at("centroid"));
  detail::matrix_from_json(j.at("pca_frame"), s.pca_frame);
}

void to_json(nlohmann::json& j, const SegmentAbstraction& s) {
  j = nlohmann::json{{"segment", s.segment}, {"volume", s.volume}, {"surfaces", s.surfaces}, {"coverage", s.coverage}};
}
void from_json(const nlohmann::json& j, SegmentAbstraction& s) {
  s.segment = detail::int_from_json(j.at("segment"));
  s.volume = j.at("volume").get<Mesh>();
  s.surfaces = j.at("surfaces").get<std::vector<Surface>>();
  s.coverage = j.at("coverage").get<double>();
}

void to_json(nlohmann::json& j, const Abstraction& a) {
  j = nlohmann::json{{"shape_id", a.shape_id}, {"segments", a.segments}};
}
void from_json(const nlohmann::json& j, Abstraction& a) {
  a.shape_id = j.at("shape_id").get<std::string>();
  a.segments = j.at("segments").get<std::vector<SegmentAbstraction>>();
}

void to_json(nlohmann::json& j, const SurfaceRef& s) { j = nlohmann::json{s.shape, s.segment, s.surface}; }
void from_json(const nlohmann::json& j, SurfaceRef& s) {
  s.shape = detail::int_from_json(j.at(0));
  s.segment = detail::int_from_json(j.at(1));
  s.surface = detail::int_from_json(j.at(2));
}

void to_json(nlohmann::json& j, const Clustering& c) {
  j = nlohmann::json{{"surfaces", c.surfaces},
                     {"cluster", c.cluster},
                     {"seed_clusters", c.seed_clusters},
                     {"cluster_count", c.cluster_count}};
}
void from_json(const nlohmann::json& j, Clustering& c) {
  c.surfaces = j.at("surfaces").get<std::vector<SurfaceRef>>();
  c.cluster = detail::ints_from_json(j.at("cluster"));
  c.seed_clusters = detail::ints_from_json(j.at("seed_clusters"));
  c.cluster_count = detail::int_from_json(j.at("cluster_count"));
}

void to_json(nlohmann::json& j, const DofStatistics& d) {
  j = nlohmann::json{{"dof", to_string(d.dof)},     {"state", to_string(d.state)}, {"mean", d.mean},
                     {"std", d.std},                {"min", d.min},                {"max", d.max},
                     {"range_min", d.range_min},    {"range_max", d.range_max},    {"threshold", d.threshold},
                     {"count", d.count}};
}
void from_json(const nlohmann::json& j, DofStatistics& d) {
  d.dof = dof_from_string(j.at("dof").get<std::string>());
  d.state = dof_state_from_string(j.at("state").get<std::string>());
  d.mean = j.at("mean").get<double>();
  d.std = j.at("std").get<double>();
  d.min = j.at("min").get<double>();
  d.max = j.at("max").get<double>();
  d.range_min = j.value("range_min", d.mean);
  d.range_max = j.value("range_max", d.mean);
  d.threshold = j.value("threshold", 0.0);
  d.count = j.value("count", 0);
}

void to_json(nlohmann::json& j, const HandleInstance& h) {
  nlohmann::json values = nlohmann::json::object();
  for (const auto& [dof, value] : h.values) values[to_string(dof)] = value;
  j = nlohmann::json{{"shape", h.shape},
                     {"shape_id", h.shape_id},
                     {"segment", h.segment},
                     {"surface", h.surface},
                     {"values", values}};
}
void from_json(const nlohmann::json& j, HandleInstance& h) {
  h.shape = detail::int_from_json(j.at("shape"));
  h.shape_id = j.at("shape_id").get<std::string>();
  h.segment = detail::int_from_json(j.at("segment"));
  h.surface = detail::int_from_json(j.at("surface"));
  h.values.clear();
  for (const auto& [name, value] : j.at("values").items()) h.values[dof_from_string(name)] = value.get<double>();
}

void to_json(nlohmann::json& j, const Handle& h) {
  j = nlohmann::json{{"cluster", h.cluster},
                     {"name", h.name},
                     {"family", to_string(h.family)},
                     {"p_plane", h.p_plane},
                     {"p_sphere", h.p_sphere},
                     {"p_cylinder", h.p_cylinder},
                     {"centroid", detail::vec3_to_json(h.centroid)},
                     {"normal", detail::vec3_to_json(h.normal)},
                     {"symmetric_pair", h.symmetric_pair},
                     {"dofs", h.dofs},
                     {"instances", h.instances}};
}
void from_json(const nlohmann::json& j, Handle& h) {
  h.cluster = detail::int_from_json(j.at("cluster"));
  h.name = j.at("name").get<std::string>();
  h.family = surface_family_from_string(j.at("family").get<std::string>());
  h.p_plane = j.value("p_plane", 0.0);
  h.p_sphere = j.value("p_sphere", 0.0);
  h.p_cylinder = j.value("p_cylinder", 0.0);
  h.centroid = j.contains("centroid") ? detail::vec3_from_json(j.at("centroid")) : Eigen::Vector3d::Zero();
  h.normal = j.contains("normal") ? detail::vec3_from_json(j.at("normal")) : Eigen::Vector3d::Zero();
  h.symmetric_pair = j.value("symmetric_pair", -1);
  h.dofs = j.at("dofs").get<std::vector<DofStatistics>>();
  h.instances = j.value("instances", std::vector<HandleInstance>{});
}

void to_json(nlohmann::json& j, const Conditional& c) {
  j = nlohmann::json{{"dependent_handle", c.dependent_handle},
                     {"dependent_dof", to_string(c.dependent_dof)},
                     {"source_handle", c.source_handle},
                     {"source_dof", to_string(c.source_dof)},
                     {"mean_dependent", c.mean_dependent},
                     {"mean_source", c.mean_source},
                     {"slope", c.slope},
                     {"residual_std", c.residual_std},
                     {"correlation", c.correlation},
                     {"count", c.count},
                     {"same_segment", c.same_segment},
                     {"same_primitive", c.same_primitive}};
}
void from_json(const nlohmann::json& j, Conditional& c) {
  c.dependent_handle = detail::int_from_json(j.at("dependent_handle"));
  c.dependent_dof = dof_from_string(j.at("dependent_dof").get<std::string>());
  c.source_handle = detail::int_from_json(j.at("source_handle"));
  c.source_dof = dof_from_string(j.at("source_dof").get<std::string>());
  c.mean_dependent = j.at("mean_dependent").get<double>();
  c.mean_source = j.at("mean_source").get<double>();
  c.slope = j.at("slope").get<double>();
  c.residual_std = j.at("residual_std").get<double>();
  c.correlation = j.at("correlation").get<double>();
  c.count = j.value("count", 0);
  c.same_segment = j.value("same_segment", false);
  c.same_primitive = j.value("same_primitive", false);
}

void to_json(nlohmann::json& j, const ContactEdge& e) {
  j = nlohmann::json{{"a", e.a}, {"b", e.b}, {"count", e.count}, {"same_segment", e.same_segment}};
}
void from_json(const nlohmann::json& j, ContactEdge& e) {
  e.a = detail::int_from_json(j.at("a"));
  e.b = detail::int_from_json(j.at("b"));
  e.count = j.value("count", 0);
  e.same_segment = j.value("same_segment", false);
}

void to_json(nlohmann::json& j, const HandleModel& m) {
  j = nlohmann::json{{"category", m.category},
                     {"handles", m.handles},
                     {"conditionals", m.conditionals},
                     {"contacts", m.contacts},
                     {"anchors", m.anchors},
                     {"significant", m.significant},
                     {"identities", m.identities},
                     {"shape_scale", m.shape_scale},
                     {"shape_floor", m.shape_floor}};
}
void from_json(const nlohmann::json& j, HandleModel& m) {
  m.category = j.at("category").get<std::string>();
  m.handles = j.at("handles").get<std::vector<Handle>>();
  m.conditionals = j.at("conditionals").get<std::vector<Conditional>>();
  m.contacts = j.at("contacts").get<std::vector<ContactEdge>>();
  m.anchors = detail::ints_from_json(j.at("anchors"));
  m.significant = j.value("significant", std::vector<int>{});
  m.identities = j.value("identities", std::vector<int>{});
  m.shape_scale = j.value("shape_scale", std::vector<double>{});
  m.shape_floor = j.value("shape_floor", std::vector<double>{});
}

void to_json(nlohmann::json& j, const DofTarget& t) {
  j = nlohmann::json{{"dof", to_string(t.dof)}, {"value", t.value}, {"relative", t.relative}, {"offset", t.offset}};
}
void from_json(const nlohmann::json& j, DofTarget& t) {
  t.dof = dof_from_string(j.at("dof").get<std::string>());
  t.value = j.at("value").get<double>();
  t.relative = j.value("relative", false);
  t.offset = j.value("offset", false);
}

void to_json(nlohmann::json& j, const Silhouette& s) {
  j = nlohmann::json{{"view", s.view}, {"space", s.space}, {"outline", s.outline}, {"far_side", s.far_side},
                     {"points", s.points}};
}
void from_json(const nlohmann::json& j, Silhouette& s) {
  s.view = j.at("view").get<std::string>();
  s.space = j.at("space").get<std::string>();
  s.outline = j.value("outline", "upper");
  s.far_side = j.value("far_side", "stay");
  s.points = j.at("points").get<std::vector<std::array<double, 2>>>();
}
void to_json(nlohmann::json& j, const SilhouetteEdit& s) {
  j = nlohmann::json{{"edit", s.edit}, {"handle", s.handle}, {"handle_name", s.handle_name}, {"silhouette", s.silhouette}};
}
void from_json(const nlohmann::json& j, SilhouetteEdit& s) {
  s.edit = detail::int_from_json(j.at("edit"));
  s.handle = detail::int_from_json(j.at("handle"));
  s.handle_name = j.at("handle_name").get<std::string>();
  s.silhouette = j.at("silhouette").get<Silhouette>();
}
void to_json(nlohmann::json& j, const Edit& e) {
  j = nlohmann::json{{"shape_id", e.shape_id}, {"handle", e.handle}, {"targets", e.targets}};
  if (e.silhouette) j["silhouette"] = *e.silhouette;
}
void from_json(const nlohmann::json& j, Edit& e) {
  e.shape_id = j.at("shape_id").get<std::string>();
  e.handle = j.at("handle").get<std::string>();
  e.targets = j.at("targets").get<std::vector<DofTarget>>();
  e.silhouette.reset();
  if (j.contains("silhouette")) e.silhouette = j.at("silhouette").get<Silhouette>();
}

void to_json(nlohmann::json& j, const TermProvenance& t) {
  j = nlohmann::json{{"kind", t.kind},
                     {"label", t.label},
                     {"conditional", t.conditional},
                     {"weight", t.weight},
                     {"sigma", t.sigma},
                     {"residual_before", t.residual_before},
                     {"residual_after", t.residual_after}};
}
void from_json(const nlohmann::json& j, TermProvenance& t) {
  t.kind = j.at("kind").get<std::string>();
  t.label = j.at("label").get<std::string>();
  t.conditional = j.value("conditional", -1);
  t.weight = j.at("weight").get<double>();
  t.sigma = j.at("sigma").get<double>();
  t.residual_before = j.at("residual_before").get<double>();
  t.residual_after = j.at("residual_after").get<double>();
}

void to_json(nlohmann::json& j, const PlannedHandle& p) {
  j = nlohmann::json{{"handle", p.handle}, {"name", p.name},     {"role", to_string(p.role)},
                     {"before", p.before}, {"values", p.values}, {"reason", p.reason}};
  if (!p.provenance.empty()) j["provenance"] = p.provenance;
}
void from_json(const nlohmann::json& j, PlannedHandle& p) {
  p.handle = detail::int_from_json(j.at("handle"));
  p.role = handle_role_from_string(j.at("role").get<std::string>());
  p.values = j.at("values").get<std::map<std::string, double>>();
  p.reason = j.value("reason", "");
  p.name = j.value("name", "");
  p.before = j.value("before", std::map<std::string, double>{});
  p.provenance = j.value("provenance", std::map<std::string, std::vector<TermProvenance>>{});
}

void to_json(nlohmann::json& j, const SoftConstraintViolation& v) {
  j = nlohmann::json{{"conditional", v.conditional},
                     {"label", v.label},
                     {"dependent_handle", v.dependent_handle},
                     {"dependent_dof", to_string(v.dependent_dof)},
                     {"source_handle", v.source_handle},
                     {"source_dof", to_string(v.source_dof)},
                     {"value", v.value},
                     {"expected", v.expected},
                     {"z", v.z},
                     {"untouched", v.untouched}};
}
void from_json(const nlohmann::json& j, SoftConstraintViolation& v) {
  v.conditional = detail::int_from_json(j.at("conditional"));
  v.label = j.value("label", "");
  v.dependent_handle = detail::int_from_json(j.at("dependent_handle"));
  v.dependent_dof = dof_from_string(j.at("dependent_dof").get<std::string>());
  v.source_handle = detail::int_from_json(j.at("source_handle"));
  v.source_dof = dof_from_string(j.at("source_dof").get<std::string>());
  v.value = j.at("value").get<double>();
  v.expected = j.at("expected").get<double>();
  v.z = j.at("z").get<double>();
  v.untouched = j.value("untouched", false);
}

void to_json(nlohmann::json& j, const ResolvedDofValue& v) {
  j = nlohmann::json{{"edit", v.edit},
                     {"handle", v.handle},
                     {"handle_name", v.handle_name},
                     {"dof", to_string(v.dof)},
                     {"requested", v.requested},
                     {"before", v.before},
                     {"value", v.value},
                     {"beyond_range", v.beyond_range}};
}
void from_json(const nlohmann::json& j, ResolvedDofValue& v) {
  v.edit = detail::int_from_json(j.at("edit"));
  v.handle = detail::int_from_json(j.at("handle"));
  v.handle_name = j.value("handle_name", "");
  v.dof = dof_from_string(j.at("dof").get<std::string>());
  v.requested = j.value("requested", "");
  v.before = j.at("before").get<double>();
  v.value = j.at("value").get<double>();
  v.beyond_range = j.value("beyond_range", false);
}

void to_json(nlohmann::json& j, const EditPlan& p) {
  j = nlohmann::json{{"shape_id", p.shape_id},
                     {"task", p.task},
                     {"kind", p.kind},
                     {"constraints", p.constraints},
                     {"plugin", p.plugin},
                     {"status", p.status},
                     {"converged", p.converged},
                     {"iterations", p.iterations},
                     {"objective_before", p.objective_before},
                     {"objective", p.objective},
                     {"seconds", p.seconds},
                     {"message", p.message},
                     {"variables", p.variables},
                     {"terms", p.terms},
                     {"user_values", p.user_values},
                     {"silhouettes", p.silhouettes},
                     {"notes", p.notes},
                     {"soft_sigmas", p.soft_sigmas},
                     {"violations_before", p.violations_before},
                     {"violations_after", p.violations_after},
                     {"handles", p.handles}};
}
void from_json(const nlohmann::json& j, EditPlan& p) {
  p.shape_id = j.at("shape_id").get<std::string>();
  p.handles = j.at("handles").get<std::vector<PlannedHandle>>();
  p.converged = j.at("converged").get<bool>();
  p.iterations = detail::int_from_json(j.at("iterations"));
  p.objective = j.at("objective").get<double>();
  p.message = j.value("message", "");
  p.task = j.value("task", -1);
  p.kind = j.value("kind", "");
  p.constraints = j.value("constraints", "");
  p.plugin = j.value("plugin", "");
  p.status = j.value("status", "");
  p.objective_before = j.value("objective_before", 0.0);
  p.seconds = j.value("seconds", 0.0);
  p.variables = j.value("variables", 0);
  p.terms = j.value("terms", 0);
  p.user_values = j.value("user_values", std::vector<ResolvedDofValue>{});
  p.silhouettes = j.value("silhouettes", std::vector<SilhouetteEdit>{});
  p.notes = j.value("notes", std::vector<std::string>{});
  p.soft_sigmas = j.value("soft_sigmas", 0.0);
  p.violations_before = j.value("violations_before", std::vector<SoftConstraintViolation>{});
  p.violations_after = j.value("violations_after", std::vector<SoftConstraintViolation>{});
}

}  // namespace cohandle
