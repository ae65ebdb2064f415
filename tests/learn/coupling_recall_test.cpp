#include "cohandle/learn/coupling_recall.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/generate/generator.h"
#include "cohandle/learn/surface_truth.h"

namespace {

using cohandle::Conditional;
using cohandle::Coupling;
using cohandle::CouplingRecallOptions;
using cohandle::Dof;
using cohandle::HandleModel;
using cohandle::ParameterWitness;

Conditional link(int dependent, Dof dependent_dof, int source, Dof source_dof) {
  Conditional c;
  c.dependent_handle = dependent;
  c.dependent_dof = dependent_dof;
  c.source_handle = source;
  c.source_dof = source_dof;
  return c;
}

// Handles 0 (wheel treads), 1 (housings), 2 (body sides), 3 (body ends); couplings
// housing_radius <- wheel_radius and width <- length.
struct RecallFixture {
  HandleModel model;
  std::vector<std::vector<std::string>> surfaces = {
      {"wheel-a:tread", "wheel-b:tread"}, {"housing-a:inner"}, {"body:left", "body:right"}, {"body:front"}};
  std::vector<Coupling> couplings = {{"housing_radius", "wheel_radius", 1.15, 0.0, 0.005, ""},
                                     {"width", "length", 0.25, 0.7, 0.04, ""}};
  std::vector<ParameterWitness> witnesses = {
      {"wheel_radius", {"wheel-a:tread", "wheel-b:tread"}, {Dof::R, Dof::Sy}, ""},
      {"housing_radius", {"housing-a:inner"}, {Dof::R}, ""},
      {"width", {"body:left", "body:right"}, {Dof::Tx}, ""},
      {"length", {"body:front"}, {Dof::Tz}, ""},
  };
  RecallFixture() { model.handles.resize(4); }
};

TEST(CouplingRecall, recalls_a_coupling_linked_in_either_direction) {
  RecallFixture f;
  // The housing/wheel link is stored with the wheel as the dependent: still the coupling.
  f.model.conditionals = {link(2, Dof::Sx, 3, Dof::Tz), link(0, Dof::Sy, 1, Dof::R)};
  cohandle::CouplingRecall r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {});
  EXPECT_EQ(r.couplings, 2);
  EXPECT_EQ(r.recalled, 1);
  EXPECT_DOUBLE_EQ(r.recall, 0.5);
  EXPECT_EQ(r.top, 2);
  EXPECT_EQ(r.recalled_by, (std::vector<int>{1, -1}));
}

TEST(CouplingRecall, needs_a_dof_of_the_witness) {
  RecallFixture f;
  // Body sides witness the width through tx only; sx of the sides does not count.
  f.model.conditionals = {link(2, Dof::Sx, 3, Dof::Tz), link(2, Dof::Tx, 0, Dof::R)};
  cohandle::CouplingRecall r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {});
  EXPECT_EQ(r.recalled, 0);
  f.model.conditionals.push_back(link(2, Dof::Tx, 3, Dof::Tz));
  r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {});
  EXPECT_EQ(r.recalled_by, (std::vector<int>{-1, 2}));
}

TEST(CouplingRecall, a_dof_stands_for_the_dofs_the_geometry_makes_one_quantity_with_it) {
  RecallFixture f;
  // Handle 4 is the mirror image of the housing (1), handle 5 a face of the body's box whose
  // plane contains z, like the body's front (3): neither witnesses anything itself.
  f.surfaces.push_back({});
  f.surfaces.push_back({});
  f.model.handles.resize(6);
  f.model.handles[1].symmetric_pair = 4;
  f.model.handles[4].symmetric_pair = 1;
  for (int h : {3, 5}) f.model.handles[h].family = cohandle::SurfaceFamily::Plane;
  f.model.handles[3].normal = Eigen::Vector3d::UnitX();
  f.model.handles[5].normal = Eigen::Vector3d::UnitY();
  Conditional same_box = link(5, Dof::Tz, 3, Dof::Tz);
  same_box.same_primitive = true;
  f.model.conditionals = {link(4, Dof::R, 1, Dof::R), same_box, link(4, Dof::R, 0, Dof::Sy),
                          link(2, Dof::Tx, 5, Dof::Tz)};
  f.model.identities = {0, 1};
  f.model.significant = {2, 3};
  cohandle::CouplingRecall r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {});
  EXPECT_EQ(r.recalled_by, (std::vector<int>{2, 3}));
  CouplingRecallOptions own;
  own.through_geometric_identities = false;
  r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, own);
  EXPECT_EQ(r.recalled_by, (std::vector<int>{-1, -1}));
  // An identity by tolerance alone (no mirror image, not one primitive) credits nothing.
  f.model.handles[1].symmetric_pair = f.model.handles[4].symmetric_pair = -1;
  f.model.conditionals[1].same_primitive = false;
  r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {});
  EXPECT_EQ(r.recalled_by, (std::vector<int>{-1, -1}));
}

TEST(CouplingRecall, one_statistic_recalls_one_coupling) {
  // The body front's tz witnesses both the length and (here) the housing radius; one link of it
  // with a handle witnessing the wheel radius and the width both links both couplings.
  RecallFixture f;
  f.witnesses.push_back({"housing_radius", {"body:front"}, {Dof::Tz}, ""});
  f.witnesses.push_back({"wheel_radius", {"body:left", "body:right"}, {Dof::Tx}, ""});
  f.model.conditionals = {link(3, Dof::Tz, 2, Dof::Tx)};
  cohandle::CouplingRecall r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {});
  EXPECT_EQ(r.recalled, 1);
  EXPECT_EQ(r.recalled_by, (std::vector<int>{0, -1}));
  EXPECT_EQ(r.rank, (std::vector<int>{0, 0}));  // the first link of each, matched or not
  CouplingRecallOptions every;
  every.one_coupling_per_statistic = false;
  r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, every);
  EXPECT_EQ(r.recalled_by, (std::vector<int>{0, 0}));
  // A second statistic that links only the first coupling frees the shared one for the second:
  // the matching is a maximum one, not first come first served.
  f.model.conditionals.push_back(link(1, Dof::R, 0, Dof::R));
  r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {});
  EXPECT_EQ(r.recalled, 2);
  EXPECT_EQ(r.recalled_by, (std::vector<int>{1, 0}));
}

TEST(CouplingRecall, searches_only_the_strongest_conditionals) {
  RecallFixture f;
  for (int k = 0; k < 30; ++k) f.model.conditionals.push_back(link(3, Dof::Tz, 0, Dof::R));
  f.model.conditionals.push_back(link(1, Dof::R, 0, Dof::R));
  CouplingRecallOptions options;
  options.min_top = 20;
  options.top_fraction = 0.1;  // ceil(3.1) = 4 < 20: K = 20
  cohandle::CouplingRecall r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, options);
  EXPECT_EQ(r.top, 20);
  EXPECT_EQ(r.recalled, 0);
  options.top_fraction = 1.0;
  r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, options);
  EXPECT_EQ(r.top, 31);
  EXPECT_EQ(r.recalled_by[0], 30);
}

TEST(CouplingRecall, rejects_bad_options_and_sizes) {
  RecallFixture f;
  CouplingRecallOptions options;
  options.min_top = 0;
  EXPECT_THROW(cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, options),
               cohandle::InputError);
  options.min_top = 20;
  options.in_plane_deg = 90.0;
  EXPECT_THROW(cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, options),
               cohandle::InputError);
  f.surfaces.pop_back();
  EXPECT_THROW(cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {}), cohandle::InputError);
  f.surfaces.push_back({});
  f.model.conditionals = {link(7, Dof::R, 0, Dof::R)};
  EXPECT_THROW(cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {}), cohandle::InputError);
}

TEST(CouplingRecall, a_handle_witnesses_only_what_it_measures_of_the_surface) {
  RecallFixture f;
  f.model.conditionals = {link(0, Dof::Sy, 1, Dof::R)};
  cohandle::HandleTruthAgreement agreement(4);
  agreement[0][{Dof::Sy, "wheel-a:tread"}] = 0.95;
  agreement[1][{Dof::R, "housing-a:inner"}] = 0.5;  // the handle's r is not the housing's
  CouplingRecallOptions options;
  options.min_witness_agreement = 0.9;
  cohandle::CouplingRecall r =
      cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, options, &agreement);
  EXPECT_EQ(r.recalled_by, (std::vector<int>{-1, -1}));
  options.min_witness_agreement = 0.4;
  r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, options, &agreement);
  EXPECT_EQ(r.recalled_by, (std::vector<int>{0, -1}));
  // No agreement measured (too few instances, no variance): no witness, unless the check is off.
  agreement[1].clear();
  r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, options, &agreement);
  EXPECT_EQ(r.recalled_by, (std::vector<int>{-1, -1}));
  options.min_witness_agreement = -1.0;
  r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, options, &agreement);
  EXPECT_EQ(r.recalled_by, (std::vector<int>{0, -1}));
  // Without agreement, the witness table alone.
  r = cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {});
  EXPECT_EQ(r.recalled_by, (std::vector<int>{0, -1}));

  agreement.pop_back();
  EXPECT_THROW(cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, {}, &agreement),
               cohandle::InputError);
  options.min_witness_agreement = 1.5;
  EXPECT_THROW(cohandle::coupling_recall(f.model, f.surfaces, f.couplings, f.witnesses, options), cohandle::InputError);
}

// A half cylinder (an arch) of radius 0.7 about the x axis from x = -1 to x = 3, centred at
// height 0.5, as truth surface 2, and a unit square in the plane z = 5 as truth surface 0.
TEST(TruthSurfaceDofs, measures_boxes_spans_and_an_arch_s_circle) {
  cohandle::Mesh mesh;
  const int around = 12;
  std::vector<Eigen::RowVector3d> v;
  for (int j = 0; j <= around; ++j) {
    const double a = 3.14159265358979323846 * j / around;
    v.push_back({-1.0, 0.5 + 0.7 * std::sin(a), 0.7 * std::cos(a)});
    v.push_back({3.0, 0.5 + 0.7 * std::sin(a), 0.7 * std::cos(a)});
  }
  const int square = static_cast<int>(v.size());
  for (const auto& p : {Eigen::RowVector3d(0, 0, 5), Eigen::RowVector3d(1, 0, 5), Eigen::RowVector3d(1, 2, 5),
                        Eigen::RowVector3d(0, 2, 5)}) {
    v.push_back(p);
  }
  mesh.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t k = 0; k < v.size(); ++k) mesh.V.row(static_cast<Eigen::Index>(k)) = v[k];
  std::vector<Eigen::RowVector3i> faces;
  std::vector<int> face_surface;
  for (int j = 0; j < around; ++j) {
    faces.push_back({2 * j, 2 * j + 2, 2 * j + 1});
    faces.push_back({2 * j + 1, 2 * j + 2, 2 * j + 3});
    face_surface.insert(face_surface.end(), {2, 2});
  }
  faces.push_back({square, square + 1, square + 2});
  faces.push_back({square, square + 2, square + 3});
  face_surface.insert(face_surface.end(), {0, 0});
  mesh.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t k = 0; k < faces.size(); ++k) mesh.F.row(static_cast<Eigen::Index>(k)) = faces[k];

  auto arch = cohandle::truth_surface_dofs(mesh, face_surface, 2);
  EXPECT_NEAR(arch.at(Dof::R), 0.7, 1e-9);
  EXPECT_NEAR(arch.at(Dof::L), 4.0, 1e-9);
  EXPECT_NEAR(arch.at(Dof::Sx), 4.0, 1e-12);
  EXPECT_NEAR(arch.at(Dof::Sy), 0.7, 1e-12);
  EXPECT_NEAR(arch.at(Dof::Sz), 1.4, 1e-12);
  EXPECT_NEAR(arch.at(Dof::Tx), 1.0, 1e-12);
  EXPECT_NEAR(arch.at(Dof::Ty), 0.85, 1e-12);
  EXPECT_EQ(arch.count(Dof::Rx), 0u);
  auto plane = cohandle::truth_surface_dofs(mesh, face_surface, 0);
  EXPECT_NEAR(plane.at(Dof::Sx), 1.0, 1e-12);
  EXPECT_NEAR(plane.at(Dof::Sy), 2.0, 1e-12);
  EXPECT_NEAR(plane.at(Dof::Sz), 0.0, 1e-12);
  EXPECT_NEAR(plane.at(Dof::Tz), 5.0, 1e-12);
  EXPECT_TRUE(cohandle::truth_surface_dofs(mesh, face_surface, 1).empty());
  face_surface.pop_back();
  EXPECT_THROW(cohandle::truth_surface_dofs(mesh, face_surface, 0), cohandle::InputError);
}

// Four shapes, each one rectangle of width w and height 1 in the plane z = 0 (truth surface 0);
// a handle with one instance per shape whose sx is the width in the handle frame and whose sy is
// unrelated to the height.
TEST(CouplingRecall, agreement_correlates_instances_with_their_truth_surfaces_in_the_handle_frame) {
  const double width[] = {1.0, 1.5, 2.0, 3.0}, scale[] = {1.0, 2.0, 1.0, 2.0}, unrelated[] = {1.0, 3.0, 2.0, 0.5};
  cohandle::Collection c;
  cohandle::GroundTruth t;
  t.family = "cars";
  t.surface_names = {"panel"};
  std::vector<cohandle::Abstraction> abstractions(4);
  HandleModel model;
  model.handles.resize(1);
  for (int k = 0; k < 4; ++k) {
    cohandle::Shape s;
    s.id = "m" + std::to_string(k);
    s.mesh.V.resize(4, 3);
    s.mesh.V << 0, 0, 0, width[k], 0, 0, width[k], 1, 0, 0, 1, 0;
    s.mesh.F.resize(2, 3);
    s.mesh.F << 0, 1, 2, 0, 2, 3;
    c.shapes.push_back(s);
    t.models.push_back({s.id, {}, {0, 0}});
    abstractions[static_cast<std::size_t>(k)].segments.resize(1);
    abstractions[static_cast<std::size_t>(k)].segments[0].surfaces.resize(1);
    abstractions[static_cast<std::size_t>(k)].segments[0].surfaces[0].support_faces = {0, 1};
    model.handles[0].instances.push_back(
        {k, s.id, 0, 0, {{Dof::Sx, width[k] * scale[k]}, {Dof::Sy, unrelated[k]}, {Dof::Rx, 3.0 * k}}});
    model.shape_scale.push_back(scale[k]);
  }
  c.truth = t;
  cohandle::HandleTruthAgreement a = cohandle::handle_truth_agreement(c, abstractions, model);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_NEAR(a[0].at({Dof::Sx, "panel"}), 1.0, 1e-12);
  // The truth's sy is the height times the shape's scale: 1, 2, 1, 2.
  EXPECT_NEAR(a[0].at({Dof::Sy, "panel"}), 0.25 / std::sqrt(3.6875), 1e-12);
  EXPECT_EQ(a[0].count({Dof::Rx, "panel"}), 0u);  // the truth measures no angle
  EXPECT_EQ(a[0].count({Dof::Sz, "panel"}), 0u);  // the instances do not have it
  // Two instances are too few to correlate.
  model.handles[0].instances.resize(2);
  EXPECT_TRUE(cohandle::handle_truth_agreement(c, abstractions, model)[0].empty());
  c.truth.reset();
  EXPECT_THROW(cohandle::handle_truth_agreement(c, abstractions, model), cohandle::InputError);
}

// One shape of three triangles: faces 0 and 1 (area 0.5 each) are truth surface 1, face 2
// (area 2) is surface 0.
cohandle::Collection three_triangles() {
  cohandle::Collection c;
  cohandle::Shape s;
  s.id = "m";
  s.mesh.V.resize(7, 3);
  s.mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 2, 0, 1, 0, 2, 1;
  s.mesh.F.resize(3, 3);
  s.mesh.F << 0, 1, 2, 1, 3, 2, 4, 5, 6;
  c.shapes.push_back(s);
  cohandle::GroundTruth t;
  t.family = "cars";
  t.surface_names = {"big", "small"};
  t.models.push_back({"m", {}, {1, 1, 0}});
  c.truth = t;
  return c;
}

TEST(CouplingRecall, maps_handles_to_truth_surfaces_by_area_and_share) {
  cohandle::Collection c = three_triangles();
  std::vector<cohandle::Abstraction> abstractions(1);
  abstractions[0].segments.resize(1);
  auto& surfaces = abstractions[0].segments[0].surfaces;
  surfaces.resize(3);
  surfaces[0].support_faces = {0, 1, 2};  // area 1 of "small" against 2 of "big"
  surfaces[1].support_faces = {0};
  surfaces[2].support_faces = {};
  EXPECT_EQ(cohandle::surface_truth_ids(c, abstractions, {{0, 0, 0}, {0, 0, 1}, {0, 0, 2}}),
            (std::vector<int>{0, 1, -1}));

  HandleModel model;
  model.handles.resize(2);
  for (int k = 0; k < 4; ++k) model.handles[0].instances.push_back({0, "m", 0, 0, {}});
  model.handles[0].instances.push_back({0, "m", 0, 1, {}});  // 1 in 5 instances is "small"
  model.handles[1].instances.push_back({0, "m", 0, 2, {}});
  auto names = cohandle::handle_truth_surfaces(c, abstractions, model, 0.2);
  EXPECT_EQ(names[0], (std::vector<std::string>{"big", "small"}));
  EXPECT_TRUE(names[1].empty());
  names = cohandle::handle_truth_surfaces(c, abstractions, model, 0.25);
  EXPECT_EQ(names[0], (std::vector<std::string>{"big"}));

  model.handles[1].instances.push_back({0, "m", 1, 0, {}});
  EXPECT_THROW(cohandle::handle_truth_surfaces(c, abstractions, model, 0.2), cohandle::InputError);
  c.truth.reset();
  EXPECT_THROW(cohandle::surface_truth_ids(c, abstractions, {{0, 0, 0}}), cohandle::InputError);
}

TEST(CouplingRecall, every_family_witnesses_its_coupled_parameters_on_its_surfaces) {
  for (const std::string& family : cohandle::family_names()) {
    cohandle::GenerateOptions options;
    options.family = family;
    options.count = 1;
    options.threads = 1;
    const cohandle::Collection c = cohandle::generate_collection(options);
    const std::set<std::string> table(c.truth->surface_names.begin(), c.truth->surface_names.end());
    std::set<std::string> witnessed;
    for (const ParameterWitness& w : cohandle::family_info(family).witnesses) {
      witnessed.insert(w.parameter);
      for (const std::string& s : w.surfaces) EXPECT_EQ(table.count(s), 1u) << family << " " << s;
    }
    ASSERT_FALSE(c.truth->couplings.empty());
    for (const Coupling& coupling : c.truth->couplings) {
      EXPECT_EQ(witnessed.count(coupling.source), 1u) << family << " " << coupling.source;
      EXPECT_EQ(witnessed.count(coupling.dependent), 1u) << family << " " << coupling.dependent;
    }
  }
}

}  // namespace

// Exact measurements of the parameters: the Chow–Liu forest of the generator's own parameters.
TEST(ParameterForestRecall, finds_a_chain_of_couplings_and_not_the_pair_it_implies) {
  cohandle::GroundTruth truth;
  truth.couplings = {{"b", "a", 1.0, 0.0, 0.1, ""}, {"c", "b", 1.0, 0.0, 0.1, ""}, {"c", "a", 1.0, 0.0, 0.1, ""}};
  // a varies; b = a + small noise; c = b + small noise; d is unrelated; e is constant.
  const double a[] = {0, 1, 2, 3, 4, 5}, nb[] = {0.1, -0.1, 0.05, 0, -0.05, 0.1}, nc[] = {0.3, -0.3, 0.2, -0.2, 0.3, -0.3};
  const double d[] = {3, -1, 4, 1, -5, 9};
  for (int m = 0; m < 6; ++m) {
    cohandle::ModelTruth t;
    t.parameters = {{"a", a[m]}, {"b", a[m] + nb[m]}, {"c", a[m] + nb[m] + nc[m]}, {"d", d[m]}, {"e", 2.0}};
    truth.models.push_back(t);
  }
  const cohandle::CouplingRecall r = cohandle::parameter_forest_recall(truth, {});
  EXPECT_EQ(r.ranked, 3);  // a-b, b-c and one edge to d; e has no variance
  EXPECT_EQ(r.recalled, 2);
  EXPECT_GE(r.rank[0], 0);
  EXPECT_GE(r.rank[1], 0);
  EXPECT_EQ(r.rank[2], -1);  // c-a is implied by the chain, not an edge of the forest
  truth.models.resize(2);
  EXPECT_THROW(cohandle::parameter_forest_recall(truth, {}), cohandle::InputError);
}

// On the generated cars and airplanes of the papers' pipelines, the sample itself holds every
// coupling: each is an edge of the parameters' forest, among its strongest.
TEST(ParameterForestRecall, the_papers_collections_hold_every_coupling) {
  for (const char* family : {"cars", "airplanes"}) {
    cohandle::GroundTruth truth;
    truth.couplings = cohandle::family_info(family).couplings;
    for (std::size_t i = 0; i < 19; ++i) {
      cohandle::ModelTruth t;
      t.parameters = cohandle::sample_parameters(family, 1, i);
      truth.models.push_back(t);
    }
    const cohandle::CouplingRecall r = cohandle::parameter_forest_recall(truth, {});
    EXPECT_EQ(r.recall, 1.0) << family;
    for (int rank : r.rank) EXPECT_LT(rank, static_cast<int>(truth.couplings.size())) << family;
  }
}
