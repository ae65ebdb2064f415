#include "cohandle/learn/learn_handles.h"

#include <algorithm>
#include <cmath>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cohandle/error.h"
#include "cohandle/learn/conditionals.h"
#include "learn_fixture.h"

using namespace cohandle;
using learn_test::find_dof;
using learn_test::handle_index;

namespace {

const learn_test::Fixture& cars() {
  static const learn_test::Fixture fx = learn_test::make_cars(12);
  return fx;
}

const LearnResult& learned() {
  static const LearnResult result = learn_test::learn(cars());
  return result;
}

// handles.json must hold numbers only where numbers belong: nlohmann writes NaN and infinity as null.
void expect_finite_json(const HandleModel& model) {
  const std::string text = nlohmann::json(model).dump();
  EXPECT_EQ(text.find("null"), std::string::npos);
  EXPECT_FALSE(std::regex_search(text, std::regex("nan|inf", std::regex::icase)));
}

}  // namespace

TEST(LearnHandles, families_come_out_plane_and_cylinder) {
  const HandleModel& m = learned().model;
  ASSERT_EQ(m.handles.size(), 6u + 4u * 3u);
  for (const Handle& h : m.handles) {
    const bool radial = h.name.find(":radial") != std::string::npos;
    EXPECT_EQ(h.family, radial ? SurfaceFamily::Cylinder : SurfaceFamily::Plane) << h.name;
    EXPECT_EQ(h.instances.size(), 12u) << h.name;
  }
  const Handle& wheel = m.handles.at(handle_index(m, "wheel-front-left:radial"));
  EXPECT_EQ(wheel.p_cylinder, 1.0);
}

TEST(LearnHandles, co_constrained_surfaces_are_refit_to_their_family) {
  const LearnResult& r = learned();
  const Surface& radial = r.co_constrained.at(3).segments.at(1).surfaces.at(0);
  ASSERT_EQ(radial.family, SurfaceFamily::Cylinder);
  ASSERT_EQ(radial.parameters.size(), 8u);
  // The mesh polygon's vertices are on the true radius; face centroids sit slightly inside.
  EXPECT_NEAR(radial.parameters[6], cars().cars.at(3).r_front_left, 0.002);
  EXPECT_NEAR(radial.parameters[7], 0.06, 1e-6);
  const Surface& top = r.co_constrained.at(0).segments.at(0).surfaces.at(4);  // "+z"
  ASSERT_EQ(top.name, "body:+z");
  ASSERT_EQ(top.family, SurfaceFamily::Plane);
  EXPECT_NEAR(top.parameters[2], 1.0, 1e-9);
  EXPECT_NEAR(top.parameters[3], 0.1, 1e-9);
}

TEST(LearnHandles, body_translation_is_fixed_and_wheel_radius_free) {
  const HandleModel& m = learned().model;
  for (const char* name : {"body:+x", "body:-x", "body:+y", "body:-y", "body:+z", "body:-z"}) {
    const Handle& h = m.handles.at(handle_index(m, name));
    for (Dof d : {Dof::Tx, Dof::Ty, Dof::Tz}) {
      ASSERT_NE(find_dof(h, d), nullptr);
      EXPECT_EQ(find_dof(h, d)->state, DofState::Fixed) << name << " " << to_string(d);
    }
  }
  const Handle& wheel = m.handles.at(handle_index(m, "wheel-front-left:radial"));
  const DofStatistics* r = find_dof(wheel, Dof::R);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->state, DofState::Free);
  EXPECT_GT(r->std, r->threshold);
  EXPECT_EQ(r->count, 12);
  const DofStatistics* l = find_dof(wheel, Dof::L);
  ASSERT_NE(l, nullptr);
  EXPECT_EQ(l->state, DofState::Fixed);
  EXPECT_EQ(find_dof(m.handles.at(handle_index(m, "body:+z")), Dof::R), nullptr);
  // Round surfaces have no principal direction, so no rotation DOFs; elongated ones do.
  for (const char* round : {"wheel-front-left:radial", "wheel-front-left:+y"}) {
    for (Dof d : {Dof::Rx, Dof::Ry, Dof::Rz}) EXPECT_EQ(find_dof(m.handles.at(handle_index(m, round)), d), nullptr);
  }
  const DofStatistics* top_rz = find_dof(m.handles.at(handle_index(m, "body:+z")), Dof::Rz);
  ASSERT_NE(top_rz, nullptr);
  EXPECT_EQ(top_rz->state, DofState::Fixed);
  EXPECT_NEAR(top_rz->mean, 0.0, 5.0);  // e1 along the body's length
}

TEST(LearnHandles, front_wheel_radii_are_coupled_at_the_top_of_the_ranking) {
  const HandleModel& m = learned().model;
  const int fl = handle_index(m, "wheel-front-left:radial"), fr = handle_index(m, "wheel-front-right:radial");
  const auto is_coupling = [&](const Conditional& c) {
    return c.dependent_handle == fr && c.dependent_dof == Dof::R && c.source_handle == fl && c.source_dof == Dof::R;
  };
  const auto it = std::find_if(m.conditionals.begin(), m.conditionals.end(), is_coupling);
  ASSERT_NE(it, m.conditionals.end());
  EXPECT_GT(it->correlation, 0.99);
  EXPECT_NEAR(it->slope, 1.0, 0.05);
  EXPECT_EQ(it->count, 12);
  // Strongest first: it leads every conditional of that dependent DOF on another wheel's radius.
  const auto first = std::find_if(m.conditionals.begin(), m.conditionals.end(), [&](const Conditional& c) {
    return c.dependent_handle == fr && c.dependent_dof == Dof::R && c.source_dof == Dof::R &&
           m.handles[c.source_handle].name.find(":radial") != std::string::npos;
  });
  EXPECT_TRUE(is_coupling(*first));
  // The rear-right radius is drawn independently of the front ones.
  const int rr = handle_index(m, "wheel-rear-right:radial");
  for (const Conditional& c : m.conditionals) {
    if (c.dependent_handle == fr && c.dependent_dof == Dof::R && c.source_handle == rr && c.source_dof == Dof::R) {
      EXPECT_LT(std::abs(c.correlation), 0.9);
    }
  }
  for (std::size_t k = 1; k < m.conditionals.size(); ++k) {
    const Conditional &a = m.conditionals[k - 1], &b = m.conditionals[k];
    EXPECT_LE(std::abs(b.correlation), std::abs(a.correlation) + 1e-12);
  }
}

TEST(LearnHandles, left_wheel_is_anchored_by_the_right_wheel) {
  const HandleModel& m = learned().model;
  ASSERT_EQ(m.anchors.size(), m.handles.size());
  // Mirroring across y = 0 maps the left wheel's outer cap (+y) to the right wheel's (-y).
  const std::pair<const char*, const char*> mirrored[] = {{"radial", "radial"}, {"+y", "-y"}, {"-y", "+y"}};
  for (const auto& [left_tag, right_tag] : mirrored) {
    const int left = handle_index(m, std::string("wheel-front-left:") + left_tag);
    const int right = handle_index(m, std::string("wheel-front-right:") + right_tag);
    ASSERT_GE(left, 0);
    ASSERT_GE(right, 0);
    EXPECT_EQ(m.handles[left].symmetric_pair, right) << left_tag;
    EXPECT_EQ(m.anchors[left], right) << left_tag;
    EXPECT_EQ(m.anchors[right], left) << left_tag;
  }
  // The body has no mirrored segment: its anchor is the farthest handle, never itself.
  const int top = handle_index(m, "body:+z");
  EXPECT_EQ(m.handles[top].symmetric_pair, -1);
  EXPECT_GE(m.anchors[top], 0);
  EXPECT_NE(m.anchors[top], top);
}

TEST(LearnHandles, contact_graph_links_wheel_cap_and_radial_surface) {
  const HandleModel& m = learned().model;
  const auto edge = [&](const std::string& x, const std::string& y) -> const ContactEdge* {
    const int a = std::min(handle_index(m, x), handle_index(m, y)), b = std::max(handle_index(m, x), handle_index(m, y));
    for (const ContactEdge& e : m.contacts) {
      if (e.a == a && e.b == b) return &e;
    }
    return nullptr;
  };
  const ContactEdge* cap = edge("wheel-front-left:radial", "wheel-front-left:+y");
  ASSERT_NE(cap, nullptr);
  EXPECT_TRUE(cap->same_segment);
  EXPECT_EQ(cap->count, 12);
  // The inner cap lies against the body side: a contact across segments.
  const ContactEdge* side = edge("wheel-front-left:-y", "body:+y");
  ASSERT_NE(side, nullptr);
  EXPECT_FALSE(side->same_segment);
  EXPECT_EQ(edge("wheel-front-left:radial", "wheel-front-right:radial"), nullptr);
  EXPECT_EQ(edge("body:+z", "body:-z"), nullptr);
  EXPECT_NE(edge("body:+z", "body:+x"), nullptr);
}

TEST(LearnHandles, result_is_finite_and_does_not_depend_on_threads) {
  expect_finite_json(learned().model);
  const LearnResult two = learn_test::learn(cars(), {}, 2);
  EXPECT_EQ(nlohmann::json(two.model).dump(), nlohmann::json(learned().model).dump());
  EXPECT_EQ(nlohmann::json(two.co_constrained).dump(), nlohmann::json(learned().co_constrained).dump());
}

TEST(LearnHandles, one_model_collection_gives_finite_fixed_handles) {
  const learn_test::Fixture fx = learn_test::make_cars(1);
  const LearnResult r = learn_test::learn(fx);
  expect_finite_json(r.model);
  EXPECT_TRUE(r.model.conditionals.empty());
  for (const Handle& h : r.model.handles) {
    for (const DofStatistics& d : h.dofs) EXPECT_EQ(d.state, DofState::Fixed) << h.name;
  }
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes.front().find("1 model"), std::string::npos);
}

TEST(LearnHandles, identical_models_have_zero_variance_and_no_conditionals) {
  const learn_test::Fixture fx = learn_test::make_cars(5, 3, 0.0);
  const LearnResult r = learn_test::learn(fx);
  expect_finite_json(r.model);
  // Sampling noise makes some DOFs vary (the angle of e1 on a disc), but nothing correlates
  // significantly.
  for (const Conditional& c : r.model.conditionals) {
    ADD_FAILURE() << r.model.handles[c.dependent_handle].name << " " << to_string(c.dependent_dof) << " | "
                  << r.model.handles[c.source_handle].name << " " << to_string(c.source_dof) << " rho "
                  << c.correlation;
  }
  const Handle& wheel = r.model.handles.at(handle_index(r.model, "wheel-rear-right:radial"));
  EXPECT_EQ(find_dof(wheel, Dof::R)->state, DofState::Fixed);
}

TEST(LearnHandles, single_surface_cluster_and_degenerate_segment_stay_finite) {
  learn_test::Fixture fx = learn_test::make_cars(4);
  // A spoiler in one model only, one of whose surfaces is flat to nothing.
  fx.segmentation.segment_names.push_back("spoiler");
  std::mt19937 rng(5);
  const learn_test::Part box = learn_test::make_box({0, 0, 0.15}, {0.05, 0.1, 0.0}, 1);
  cohandle::SegmentAbstraction sa;
  sa.segment = 5;
  sa.volume = box.mesh;
  cohandle::Surface side;  // a side of no thickness: zero area, no samples
  side.name = "spoiler:+x";
  side.segment = 5;
  side.primitive = "box";
  side.faces = box.groups[0];
  side.centroid = {0.05, 0, 0.15};
  side.samples.resize(0, 3);
  sa.surfaces.push_back(side);
  sa.surfaces.push_back(learn_test::make_surface(box, 4, 5, "spoiler", 0, rng));  // +z
  sa.surfaces.back().support_faces.clear();  // refit on its own samples
  fx.abstractions[2].segments.push_back(sa);
  const int segment_index = static_cast<int>(fx.abstractions[2].segments.size()) - 1;
  for (int s = 0; s < 2; ++s) {
    fx.clustering.surfaces.push_back({2, segment_index, s});
    fx.clustering.cluster.push_back(fx.clustering.cluster_count++);
  }
  const LearnResult r = learn_test::learn(fx);
  expect_finite_json(r.model);
  const Handle& flat = r.model.handles.at(handle_index(r.model, "spoiler:+x"));
  EXPECT_EQ(flat.instances.size(), 1u);
  EXPECT_EQ(flat.family, SurfaceFamily::FreeForm);
  for (const DofStatistics& d : flat.dofs) {
    EXPECT_EQ(d.std, 0.0);
    EXPECT_EQ(d.state, DofState::Fixed);
  }
  const std::string notes = nlohmann::json(r.notes).dump();
  EXPECT_NE(notes.find("single surface"), std::string::npos);
  EXPECT_NE(notes.find("'spoiler' occurs in one model only"), std::string::npos);
  EXPECT_NE(notes.find("zero area"), std::string::npos);
}

TEST(LearnHandles, inconsistent_input_is_an_input_error) {
  learn_test::Fixture fx = learn_test::make_cars(2);
  learn_test::Fixture missing = fx;
  missing.abstractions.pop_back();
  EXPECT_THROW(learn_test::learn(missing), InputError);
  learn_test::Fixture bad_ref = fx;
  bad_ref.clustering.surfaces[0].surface = 99;
  EXPECT_THROW(learn_test::learn(bad_ref), InputError);
  learn_test::Fixture twice = fx;
  twice.clustering.surfaces[1] = twice.clustering.surfaces[0];
  EXPECT_THROW(learn_test::learn(twice), InputError);
  learn_test::Fixture bad_id = fx;
  bad_id.clustering.cluster[0] = bad_id.clustering.cluster_count;
  EXPECT_THROW(learn_test::learn(bad_id), InputError);
  learn_test::Fixture nan = fx;
  nan.abstractions[0].segments[0].surfaces[0].samples(0, 0) = std::nan("");
  EXPECT_THROW(learn_test::learn(nan), InputError);
  LearnOptions bad;
  bad.family_threshold = 1.5;
  EXPECT_THROW(learn_test::learn(fx, bad), InputError);
}

TEST(LearnHandles, collection_frame_scales_lengths_by_model_size_and_keeps_angles) {
  learn_test::Fixture fx = cars();
  // Model 0 was twice as large in its file as the others: its unit-box values are scaled by
  // 2 / mean scale in the collection frame.
  fx.collection.shapes.at(0).frame.scale = 2.0;
  for (std::size_t i = 1; i < fx.collection.shapes.size(); ++i) fx.collection.shapes[i].frame.scale = 1.0;
  LearnOptions unit_options;
  unit_options.statistics_frame = "unit";
  const LearnResult unit = learn_test::learn(fx, unit_options);
  const LearnResult collection = learn_test::learn(fx);
  const double mean = (2.0 + static_cast<double>(fx.collection.shapes.size() - 1)) /
                      static_cast<double>(fx.collection.shapes.size());
  ASSERT_EQ(collection.model.shape_scale.size(), fx.collection.shapes.size());
  EXPECT_DOUBLE_EQ(collection.model.shape_scale[0], 2.0 / mean);
  EXPECT_DOUBLE_EQ(collection.model.shape_scale[1], 1.0 / mean);
  for (double s : unit.model.shape_scale) EXPECT_EQ(s, 1.0);
  const int h = handle_index(collection.model, "body:+z");
  ASSERT_EQ(handle_index(unit.model, "body:+z"), h);
  for (std::size_t k = 0; k < collection.model.handles[h].instances.size(); ++k) {
    const HandleInstance& a = collection.model.handles[h].instances[k];
    const HandleInstance& b = unit.model.handles[h].instances[k];
    const double s = collection.model.shape_scale.at(a.shape);
    EXPECT_NEAR(a.values.at(Dof::Sx), s * b.values.at(Dof::Sx), 1e-12);
    EXPECT_NEAR(a.values.at(Dof::Tz), s * b.values.at(Dof::Tz), 1e-12);
    if (b.values.count(Dof::Rz)) {
      EXPECT_DOUBLE_EQ(a.values.at(Dof::Rz), b.values.at(Dof::Rz));
    }
  }
}

TEST(LearnHandles, significant_statistics_are_forest_edges_between_distinct_quantities) {
  const HandleModel& m = learned().model;
  const LearnOptions defaults;
  ASSERT_FALSE(m.significant.empty() && m.identities.empty());
  const auto tolerance = [&](const Conditional& c) {
    return c.same_segment ? std::max(defaults.identity_tolerance, defaults.identity_tolerance_within_segment)
                          : defaults.identity_tolerance;
  };
  const auto restates = [&](const Conditional& c) {
    const auto rotation = [](Dof d) { return d == Dof::Rx || d == Dof::Ry || d == Dof::Rz; };
    const bool mirrored = c.dependent_dof == c.source_dof &&
                          m.handles.at(static_cast<std::size_t>(c.dependent_handle)).symmetric_pair == c.source_handle;
    return mirrored || (c.same_segment && (rotation(c.dependent_dof) || rotation(c.source_dof)));
  };
  for (int k : m.significant) {
    ASSERT_GE(k, 0);
    ASSERT_LT(k, static_cast<int>(m.conditionals.size()));
    const Conditional& c = m.conditionals[k];
    EXPECT_GT(1.0 - c.correlation * c.correlation, tolerance(c));
    EXPECT_FALSE(restates(c));
  }
  int by_rule = 0;
  for (int k : m.identities) {
    const Conditional& c = m.conditionals.at(k);
    // Within the tolerance, or a restatement by rule: a mirror image, an orientation, or a
    // primitive's centre or extent seen on two of its faces.
    if (1.0 - c.correlation * c.correlation > tolerance(c)) {
      ++by_rule;
      EXPECT_TRUE(restates(c) || (c.same_primitive && c.dependent_dof == c.source_dof))
          << m.handles.at(static_cast<std::size_t>(c.dependent_handle)).name << " " << to_string(c.dependent_dof);
    }
  }
  // The stored lists are the forest of the stored conditionals.
  const RelationForest again = relation_forest(m.conditionals, relation_forest_options(defaults, m.handles));
  EXPECT_EQ(again.significant, m.significant);
  EXPECT_EQ(again.identities, m.identities);
}
