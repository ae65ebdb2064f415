#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cohandle/error.h"
#include "cohandle/model/abstraction.h"
#include "cohandle/model/clustering.h"
#include "cohandle/model/collection.h"
#include "cohandle/model/deform_result.h"
#include "cohandle/model/edit.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/model/segmentation.h"

using namespace cohandle;

namespace {

// Serialises, parses the text back, and checks that writing the copy gives the same text:
// every field survives the trip.
template <class T>
T round_trip(const T& value) {
  std::string text = nlohmann::json(value).dump();
  T copy = nlohmann::json::parse(text).get<T>();
  EXPECT_EQ(nlohmann::json(copy).dump(), text);
  return copy;
}

Mesh tetrahedron() {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1.0 / 3.0;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  m.labels = {"a", "a", "b", "c"};
  return m;
}

Surface some_surface() {
  Surface s;
  s.name = "wheel-front-left:radial";
  s.segment = 2;
  s.family = SurfaceFamily::Cylinder;
  s.parameters = {0.1, 0.2, 0.3, 0, 0, 1, 0.35, 0.2};
  s.faces = {4, 5, 9};
  s.samples.resize(2, 3);
  s.samples << 1, 2, 3, 4, 5, 6;
  s.area = 0.25;
  s.normal = {0, 0, 1};
  s.centroid = {0.5, 0.25, -0.125};
  s.pca_frame << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return s;
}

}  // namespace

TEST(ModelJson, mesh_keeps_exact_coordinates_and_labels) {
  Mesh m = tetrahedron();
  Mesh copy = round_trip(m);
  EXPECT_EQ(copy.V, m.V);  // exact: 1/3 must survive the text form bit for bit
  EXPECT_EQ(copy.F, m.F);
  EXPECT_EQ(copy.labels, m.labels);
}

TEST(ModelJson, empty_mesh_round_trips) {
  Mesh copy = round_trip(Mesh{});
  EXPECT_EQ(copy.V.rows(), 0);
  EXPECT_EQ(copy.F.rows(), 0);
}

TEST(ModelJson, collection_with_truth_round_trips) {
  Collection c;
  c.category = "cars";
  Shape s;
  s.id = "car-00";
  s.source = "generated:cars";
  s.mesh = tetrahedron();
  s.frame.translation = {1, 2, 3};
  s.frame.scale = 4.5;
  c.shapes.push_back(s);
  GroundTruth t;
  t.family = "cars";
  t.seed = 7;
  t.surface_names = {"body:roof", "wheel-front-left:tread"};
  t.couplings.push_back({"housing_radius", "wheel_radius", 1.15, 0.0, 0.01, "housing follows wheel"});
  t.models.push_back({"car-00", {{"wheel_radius", 0.3}}, {0, 1, 1, 0}});
  c.truth = t;
  Collection copy = round_trip(c);
  ASSERT_TRUE(copy.truth.has_value());
  EXPECT_EQ(copy.truth->couplings.at(0).factor, 1.15);
  EXPECT_EQ(copy.shapes.at(0).frame.scale, 4.5);
}

TEST(ModelJson, collection_without_truth_stays_without) {
  Collection c;
  c.category = "kenney-cars";
  EXPECT_FALSE(round_trip(c).truth.has_value());
}

TEST(ModelJson, segmentation_round_trips) {
  Segmentation s;
  s.segment_names = {"body", "wheel-front-left", "wheel-front-right"};
  s.shapes.push_back({"car-00", {0, 0, 1, 2}});
  s.symmetric_pairs = {{1, 2}};
  Segmentation copy = round_trip(s);
  ASSERT_EQ(copy.symmetric_pairs.size(), 1u);
  EXPECT_EQ(copy.symmetric_pairs[0], std::make_pair(1, 2));
}

TEST(ModelJson, abstraction_and_surface_round_trip) {
  Abstraction a;
  a.shape_id = "car-03";
  SegmentAbstraction seg;
  seg.segment = 2;
  seg.volume = tetrahedron();
  seg.surfaces = {some_surface()};
  seg.coverage = 0.93;
  a.segments.push_back(seg);
  Abstraction copy = round_trip(a);
  EXPECT_EQ(copy.segments.at(0).surfaces.at(0).family, SurfaceFamily::Cylinder);
  EXPECT_EQ(copy.segments.at(0).surfaces.at(0).pca_frame, some_surface().pca_frame);
}

TEST(ModelJson, clustering_round_trips) {
  Clustering c;
  c.surfaces = {{0, 1, 2}, {1, 1, 0}};
  c.cluster = {0, 0};
  c.seed_clusters = {0};
  c.cluster_count = 1;
  EXPECT_EQ(round_trip(c).surfaces.at(1).segment, 1);
}

TEST(ModelJson, handle_model_round_trips) {
  HandleModel m;
  m.category = "cars";
  Handle h;
  h.cluster = 3;
  h.name = "wheel-front-left:radial";
  h.family = SurfaceFamily::Cylinder;
  h.p_cylinder = 0.95;
  h.centroid = {0.25, 0.18, -0.1};
  h.normal = {0, 1, 0};
  h.symmetric_pair = 1;
  h.dofs = {{Dof::R, DofState::Ranged, 0.3, 0.02, 0.25, 0.36, 0.24, 0.36, 0.018, 12},
            {Dof::Tx, DofState::Fixed, 0, 0, 0, 0}};
  h.instances.push_back({4, "car-04", 1, 0, {{Dof::R, 0.31}, {Dof::Rx, -12.5}}});
  m.handles = {h, h};
  m.conditionals.push_back({1, Dof::R, 0, Dof::R, 0.3, 0.3, 1.0, 0.01, 0.97, 12});
  m.conditionals.back().same_segment = true;
  m.conditionals.back().same_primitive = true;
  m.contacts = {{0, 1, 7, true}};
  m.anchors = {1, 0};
  HandleModel copy = round_trip(m);
  EXPECT_EQ(copy.handles.at(0).dofs.at(0).state, DofState::Ranged);
  EXPECT_EQ(copy.handles.at(0).dofs.at(0).range_min, 0.24);
  EXPECT_EQ(copy.handles.at(0).dofs.at(0).count, 12);
  EXPECT_EQ(copy.handles.at(0).instances.at(0).values.at(Dof::Rx), -12.5);
  EXPECT_EQ(copy.handles.at(0).symmetric_pair, 1);
  EXPECT_EQ(copy.handles.at(1).centroid, h.centroid);
  EXPECT_EQ(copy.conditionals.at(0).correlation, 0.97);
  EXPECT_EQ(copy.conditionals.at(0).count, 12);
  EXPECT_TRUE(copy.conditionals.at(0).same_segment);
  EXPECT_TRUE(copy.conditionals.at(0).same_primitive);
  EXPECT_TRUE(copy.contacts.at(0).same_segment);
  EXPECT_EQ(copy.contacts.at(0).count, 7);
}

TEST(ModelJson, edit_plan_and_result_round_trip) {
  Edit e{"car-03", "wheel-front-left:radial", {{Dof::R, 0.2, true, false}}, std::nullopt};
  EXPECT_TRUE(round_trip(e).targets.at(0).relative);
  EditPlan p;
  p.shape_id = "car-03";
  auto planned = [](int handle, HandleRole role, double r, const std::string& reason) {
    PlannedHandle h;
    h.handle = handle;
    h.role = role;
    h.values = {{"r", r}};
    h.reason = reason;
    return h;
  };
  p.handles.push_back(planned(0, HandleRole::UserEdited, 0.36, "asked"));
  p.handles.push_back(planned(4, HandleRole::SystemSet, 0.41, "E[r4 | r0] with rho 0.97"));
  p.converged = true;
  p.iterations = 12;
  EXPECT_EQ(round_trip(p).handles.at(1).role, HandleRole::SystemSet);
  p.handles.at(1).before = {{"r", 0.4}};
  p.handles.at(1).provenance["r"].push_back({"conditional", "P(a r | b r)", 3, 1000.0, 0.001, -0.01, 0.0});
  p.violations_after.push_back({3, "P(a r | b r)", 4, Dof::R, 0, Dof::Sz, 0.41, 0.40, 10.0});
  p.user_values.push_back({0, 0, "wheel", Dof::R, "+20%", 0.3, 0.36, true});
  p.notes = {"edit 0 is overridden"};
  p.kind = "edit";
  p.objective_before = 2.5;
  const EditPlan copy = round_trip(p);
  EXPECT_EQ(copy.handles.at(1).provenance.at("r").at(0).residual_before, -0.01);
  EXPECT_EQ(copy.handles.at(1).before.at("r"), 0.4);
  EXPECT_EQ(copy.violations_after.at(0).source_dof, Dof::Sz);
  EXPECT_EQ(copy.violations_after.at(0).z, 10.0);
  EXPECT_EQ(copy.user_values.at(0).requested, "+20%");
  EXPECT_TRUE(copy.user_values.at(0).beyond_range);
  EXPECT_EQ(copy.notes, p.notes);
  EXPECT_EQ(copy.objective_before, 2.5);
  Edit offset{"car-03", "body:+x", {{Dof::Tx, -0.05, false, true}}, std::nullopt};
  EXPECT_TRUE(round_trip(offset).targets.at(0).offset);
  Edit free_form{"car-03", "body:+y", {}, Silhouette{"top", "model", "lower", "follow", {{0.0, 0.1}, {0.5, 0.2}}}};
  const Edit free_copy = round_trip(free_form);
  ASSERT_TRUE(free_copy.silhouette.has_value());
  EXPECT_EQ(free_copy.silhouette->view, "top");
  EXPECT_EQ(free_copy.silhouette->space, "model");
  EXPECT_EQ(free_copy.silhouette->outline, "lower");
  EXPECT_EQ(free_copy.silhouette->far_side, "follow");
  EXPECT_EQ(free_copy.silhouette->points, free_form.silhouette->points);
  EXPECT_FALSE(round_trip(offset).silhouette.has_value());
  p.silhouettes.push_back({0, 2, "body:+y", *free_form.silhouette});
  const EditPlan with_silhouette = round_trip(p);
  ASSERT_EQ(with_silhouette.silhouettes.size(), 1u);
  EXPECT_EQ(with_silhouette.silhouettes[0].handle_name, "body:+y");
  EXPECT_EQ(with_silhouette.silhouettes[0].silhouette.points.at(1)[1], 0.2);
  DeformResult r;
  r.shape_id = "car-03";
  r.V = tetrahedron().V;
  r.converged = true;
  r.tets = 1200;
  r.inverted_tets = 3;
  r.volume_change = 0.125;
  r.salient_distortion = 0.0625;
  r.factorizations = 2;
  r.outside_vertices = 17;
  const DeformResult back = round_trip(r);
  EXPECT_EQ(back.V, r.V);
  EXPECT_EQ(back.tets, 1200);
  EXPECT_EQ(back.inverted_tets, 3);
  EXPECT_EQ(back.volume_change, 0.125);
  EXPECT_EQ(back.salient_distortion, 0.0625);
  EXPECT_EQ(back.factorizations, 2);
  EXPECT_EQ(back.outside_vertices, 17);
}

TEST(ModelJson, unknown_enum_name_is_an_input_error) {
  nlohmann::json j = nlohmann::json(some_surface());
  j["family"] = "torus";
  EXPECT_THROW(j.get<Surface>(), InputError);
}

TEST(ModelJson, ragged_matrix_is_rejected) {
  nlohmann::json j = nlohmann::json(tetrahedron());
  j["V"][1] = {1, 2};
  EXPECT_ANY_THROW(j.get<Mesh>());
}

// Integers of a stored result are read with their range checked: a float, a fraction or an
// integer beyond int is a JSON type error, not a cast (3e86 as int is undefined behaviour; the
// fuzzer found it in a clustering, fuzz/crashes/model_json/).
TEST(ModelJson, integers_out_of_the_range_of_int_are_type_errors) {
  for (const char* text : {R"({"cluster":[66666e5],"seed_clusters":[],"cluster_count":1,"surfaces":[]})",
                           R"({"cluster":[0.5],"seed_clusters":[],"cluster_count":1,"surfaces":[]})",
                           R"({"cluster":[4294967296],"seed_clusters":[],"cluster_count":1,"surfaces":[]})",
                           R"({"cluster":[0],"seed_clusters":[0],"cluster_count":-2147483649,"surfaces":[]})"}) {
    EXPECT_THROW(nlohmann::json::parse(text).get<cohandle::Clustering>(), nlohmann::json::type_error) << text;
  }
  // In range, negative ones too, they read as before.
  const auto c = nlohmann::json::parse(R"({"cluster":[-1, 2147483647],"seed_clusters":[0, 1],"cluster_count":2,"surfaces":[]})")
                     .get<cohandle::Clustering>();
  EXPECT_EQ(c.cluster, (std::vector<int>{-1, 2147483647}));
  // Mesh faces as well.
  EXPECT_THROW(nlohmann::json::parse(R"({"V":[[0,0,0],[1,0,0],[0,1,0]],"F":[[0,1,2.5]]})").get<cohandle::Mesh>(),
               nlohmann::json::exception);
}
