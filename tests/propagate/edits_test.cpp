// Edits: value parsing, handle matching, resolution against a model, constraint modes, errors.
#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/propagate/dof_value.h"
#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/edit_plan_report.h"
#include "cohandle/propagate/handle_motions.h"
#include "cohandle/propagate/resolve_edits.h"
#include "propagate_fixture.h"

using namespace cohandle;
using propagate_test::make_model;

namespace {

// The message of the InputError `f` throws, or "" when it throws none.
template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Edit edit(const std::string& handle, std::vector<std::pair<Dof, nlohmann::json>> set, const std::string& shape = "car-2") {
  Edit e;
  e.shape_id = shape;
  e.handle = handle;
  for (const auto& [dof, v] : set) e.targets.push_back(parse_dof_target(dof, v));
  return e;
}

ResolvedEdits resolve(const std::vector<Edit>& edits, ConstraintsMode mode = ConstraintsMode::On, int shape = 2) {
  const HandleModel m = make_model();
  return resolve_edits(m, handle_configuration(m, shape), "car-" + std::to_string(shape), edits, mode, "tasks[0]");
}

}  // namespace

TEST(DofValue, parses_absolute_relative_and_offset_forms) {
  DofTarget a = parse_dof_target(Dof::R, 0.3);
  EXPECT_FALSE(a.relative || a.offset);
  EXPECT_DOUBLE_EQ(a.value, 0.3);
  EXPECT_DOUBLE_EQ(parse_dof_target(Dof::R, "0.25").value, 0.25);
  DofTarget up = parse_dof_target(Dof::R, "+20%");
  EXPECT_TRUE(up.relative);
  EXPECT_DOUBLE_EQ(resolve_dof_target(up, 0.5), 0.6);
  DofTarget down = parse_dof_target(Dof::R, "-5%");
  EXPECT_DOUBLE_EQ(resolve_dof_target(down, 2.0), 1.9);
  DofTarget off = parse_dof_target(Dof::Tx, "-0.05");
  EXPECT_TRUE(off.offset);
  EXPECT_DOUBLE_EQ(resolve_dof_target(off, 0.25), 0.2);
  EXPECT_DOUBLE_EQ(resolve_dof_target(parse_dof_target(Dof::Tx, "+0.05"), 0.25), 0.3);
  EXPECT_DOUBLE_EQ(resolve_dof_target(parse_dof_target(Dof::Tx, -0.05), 0.25), -0.05);
  EXPECT_EQ(format_dof_target(up), "+20%");
  EXPECT_EQ(format_dof_target(off), "-0.05");
  EXPECT_EQ(format_dof_target(a), "0.3");
}

TEST(DofValue, rejects_malformed_values_naming_the_accepted_forms) {
  for (const nlohmann::json& bad : {nlohmann::json("abc"), nlohmann::json("20%"), nlohmann::json(""), nlohmann::json(true),
                                    nlohmann::json::array({1, 2}), nlohmann::json("nan"), nlohmann::json("+inf"),
                                    nlohmann::json("+2x%"), nlohmann::json("0x10"), nlohmann::json(" 1")}) {
    const std::string message = input_error([&] { parse_dof_target(Dof::R, bad); });
    EXPECT_NE(message.find("signed percentage"), std::string::npos) << bad.dump() << ": " << message;
  }
  EXPECT_NE(input_error([] { parse_dof_target(Dof::R, "20%"); }).find("\"+20%\""), std::string::npos);
}

TEST(Edits, glob_matches_handle_names) {
  const HandleModel m = make_model();
  EXPECT_EQ(match_handles(m, "wheel-front-*:radial", "x"), (std::vector<int>{3, 4}));
  EXPECT_EQ(match_handles(m, "body:+x", "x"), (std::vector<int>{0}));
  const std::string message = input_error([&] { match_handles(m, "wheel-frnt-left:radial", "tasks[2] edit 0"); });
  EXPECT_NE(message.find("tasks[2] edit 0: unknown handle 'wheel-frnt-left:radial'"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'wheel-front-left:radial'"), std::string::npos) << message;
}

TEST(Edits, resolves_absolute_relative_offset_and_glob_against_the_model) {
  ResolvedEdits r = resolve({edit("wheel-front-*:radial", {{Dof::R, "+20%"}})});
  ASSERT_EQ(r.values.size(), 2u);
  EXPECT_EQ(r.user_handles, (std::vector<int>{3, 4}));
  EXPECT_DOUBLE_EQ(r.values[0].before, 0.12);  // car-2: r = 0.10 + 0.01 * 2
  EXPECT_DOUBLE_EQ(r.values[0].value, 0.144);
  EXPECT_DOUBLE_EQ(r.values[1].value, 0.144);
  EXPECT_EQ(r.values[0].requested, "+20%");
  ResolvedEdits a = resolve({edit("body:+z", {{Dof::Sz, 0.5}, {Dof::Tz, "-0.05"}})});
  ASSERT_EQ(a.values.size(), 2u);
  EXPECT_DOUBLE_EQ(a.values[0].value, 0.5);
  EXPECT_NEAR(a.values[1].value, 0.16 - 0.05, 1e-15);
  // Relative values are taken on the model edited: car-4 has r = 0.14.
  EXPECT_NEAR(resolve({edit("wheel-front-left:radial", {{Dof::R, "+10%"}}, "car-4")}, ConstraintsMode::On, 4).values[0].value,
              0.154, 1e-15);
}

TEST(Edits, bad_input_errors_say_what_and_where) {
  // A DOF the handle does not have: r on a plane.
  std::string m = input_error([] { resolve({edit("body:+z", {{Dof::R, 0.1}})}); });
  EXPECT_NE(m.find("tasks[0] edit 0 ('body:+z'): handle 'body:+z' (plane) has no DOF 'r'"), std::string::npos) << m;
  EXPECT_NE(m.find("tz sz"), std::string::npos) << m;
  // A handle that the model does not have.
  m = input_error([] { resolve({edit("wheel-rear-left:radial", {{Dof::R, 0.2}}, "car-4")}, ConstraintsMode::On, 4); });
  EXPECT_NE(m.find("is not on model 'car-4'"), std::string::npos) << m;
  // Outside a hard bound.
  m = input_error([] { resolve({edit("wheel-front-left:radial", {{Dof::R, "-0.5"}})}); });
  EXPECT_NE(m.find("outside the hard bound r > 0"), std::string::npos) << m;
  // Two edits fixing the same DOF to different values.
  m = input_error([] {
    resolve({edit("wheel-front-left:radial", {{Dof::R, 0.13}}), edit("wheel-front-left:radial", {{Dof::R, 0.15}})});
  });
  EXPECT_NE(m.find("edits 0 and 1 set r of 'wheel-front-left:radial' to different values"), std::string::npos) << m;
  EXPECT_NE(m.find("infeasible"), std::string::npos) << m;
  // The same value twice is no conflict.
  EXPECT_EQ(resolve({edit("wheel-front-left:radial", {{Dof::R, 0.13}}), edit("wheel-front-left:radial", {{Dof::R, 0.13}})})
                .values.size(),
            1u);
  // One edit matching two adjacent handles.
  m = input_error([] { resolve({edit("body:+[xz]", {{Dof::Sx, 0.3}})}); });
  EXPECT_NE(m.find("matches the adjacent handles 'body:+x' and 'body:+z'"), std::string::npos) << m;
  // An edit without DOFs.
  m = input_error([] { resolve({edit("body:+z", {})}); });
  EXPECT_NE(m.find("sets no DOF"), std::string::npos) << m;
}

TEST(Edits, constraints_on_refuses_a_fixed_dof_naming_the_statistic) {
  const std::string m = input_error([] { resolve({edit("body:+x", {{Dof::Tx, "+0.1"}})}); });
  EXPECT_NE(m.find("DOF 'tx' of handle 'body:+x' is fixed"), std::string::npos) << m;
  EXPECT_NE(m.find("its std 0.001 over 5 instances is below the threshold 0.05"), std::string::npos) << m;
  EXPECT_NE(m.find("stages.propagation.constraints"), std::string::npos) << m;
  // A ranged DOF in `on` mode stays in its range [0.182, 0.278].
  EXPECT_NE(input_error([] { resolve({edit("wheel-rear-left:radial", {{Dof::R, 0.3}})}); }).find("outside its range"),
            std::string::npos);
  EXPECT_NO_THROW(resolve({edit("wheel-rear-left:radial", {{Dof::R, 0.25}})}));
}

TEST(Edits, ranges_mode_accepts_values_beyond_the_range_and_reports_them) {
  ResolvedEdits r = resolve({edit("body:+x", {{Dof::Tx, "+0.1"}})}, ConstraintsMode::Ranges);
  ASSERT_EQ(r.values.size(), 1u);
  EXPECT_NEAR(r.values[0].value, 0.55, 1e-12);
  EXPECT_TRUE(r.values[0].beyond_range);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("beyond its range [0.447, 0.453]"), std::string::npos) << r.notes[0];
  ResolvedEdits inside = resolve({edit("body:+x", {{Dof::Tx, 0.451}})}, ConstraintsMode::Ranges);
  EXPECT_FALSE(inside.values[0].beyond_range);
  EXPECT_TRUE(inside.notes.empty());
  // `off` ignores states and ranges.
  ResolvedEdits off = resolve({edit("body:+x", {{Dof::Tx, "+0.1"}}), edit("wheel-rear-left:radial", {{Dof::R, 0.3}})},
                              ConstraintsMode::Off);
  EXPECT_EQ(off.values.size(), 2u);
  EXPECT_TRUE(off.notes.empty());
}

TEST(Edits, later_edit_on_an_adjacent_handle_wins_and_says_so) {
  ResolvedEdits r = resolve({edit("body:+x", {{Dof::Sx, 0.36}}), edit("wheel-front-left:radial", {{Dof::R, 0.13}}),
                             edit("body:+z", {{Dof::Sz, 0.46}})});
  ASSERT_EQ(r.values.size(), 2u);
  EXPECT_EQ(r.values[0].handle, 3);
  EXPECT_EQ(r.values[1].handle, 1);
  EXPECT_EQ(r.user_handles, (std::vector<int>{3, 1}));
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("edit 0 on 'body:+x' is overridden by edit 2 on 'body:+z'"), std::string::npos) << r.notes[0];
  // Handles in contact across segments (body:+z, wheel-front-left:radial) are not adjacent.
  EXPECT_EQ(handle_adjacency(make_model())[1], (std::vector<int>{0, 2}));
}

TEST(Edits, a_model_not_in_the_collection_is_named_with_a_suggestion) {
  const std::string m = input_error([] { shape_index(propagate_test::shape_ids(), "car-7x"); });
  EXPECT_NE(m.find("model 'car-7x' is not in the collection"), std::string::npos) << m;
  EXPECT_NE(m.find("car-0, car-1"), std::string::npos) << m;
  EXPECT_EQ(shape_index(propagate_test::shape_ids(), "car-3"), 3);
}

namespace {

Edit silhouette_edit(const std::string& handle) {
  Edit e;
  e.shape_id = "car-2";
  e.handle = handle;
  Silhouette s;
  s.points = {{0.0, 0.0}, {0.5, 0.05}, {1.0, 0.0}};
  e.silhouette = s;
  return e;
}

}  // namespace

TEST(Edits, a_silhouette_makes_its_handle_user_edited_without_values) {
  ResolvedEdits r = resolve({silhouette_edit("body:+z")});
  EXPECT_TRUE(r.values.empty());
  ASSERT_EQ(r.silhouettes.size(), 1u);
  EXPECT_EQ(r.silhouettes[0].handle, 1);
  EXPECT_EQ(r.silhouettes[0].handle_name, "body:+z");
  EXPECT_EQ(r.silhouettes[0].edit, 0);
  EXPECT_EQ(r.user_handles, (std::vector<int>{1}));
  // With values too: both stand.
  Edit both = silhouette_edit("body:+z");
  both.targets.push_back(parse_dof_target(Dof::Sz, 0.46));
  r = resolve({both});
  EXPECT_EQ(r.values.size(), 1u);
  EXPECT_EQ(r.silhouettes.size(), 1u);
  // A later edit on an adjacent handle overrides the silhouette, as it would values.
  r = resolve({silhouette_edit("body:+x"), edit("body:+z", {{Dof::Sz, 0.46}})});
  EXPECT_TRUE(r.silhouettes.empty());
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("edit 0 on 'body:+x' is overridden by edit 1 on 'body:+z'"), std::string::npos) << r.notes[0];
  r = resolve({edit("body:+z", {{Dof::Sz, 0.46}}), silhouette_edit("body:+x")});
  EXPECT_TRUE(r.values.empty());
  EXPECT_EQ(r.silhouettes.size(), 1u);
}

TEST(Edits, an_edit_needs_values_or_a_good_silhouette) {
  Edit nothing;
  nothing.shape_id = "car-2";
  nothing.handle = "body:+z";
  std::string m = input_error([&] { resolve({nothing}); });
  EXPECT_NE(m.find("it sets no DOF and draws no silhouette"), std::string::npos) << m;
  Edit one = silhouette_edit("body:+z");
  one.silhouette->points.resize(1);
  m = input_error([&] { resolve({one}); });
  EXPECT_NE(m.find("tasks[0] edit 0 ('body:+z'): silhouette: a silhouette needs at least 2 points"), std::string::npos) << m;
}

TEST(HandleMotions, a_user_edited_handle_carries_its_silhouettes) {
  EditPlan plan;
  PlannedHandle user;
  user.handle = 1;
  user.role = HandleRole::UserEdited;
  PlannedHandle system;
  system.handle = 2;
  system.role = HandleRole::SystemSet;
  plan.handles = {user, system};
  SilhouetteEdit s;
  s.handle = 1;
  s.silhouette.points = {{0.0, 0.0}, {1.0, 0.1}};
  plan.silhouettes = {s, s};
  const std::vector<HandleMotion> motions = handle_motions(plan);
  ASSERT_EQ(motions.size(), 2u);
  EXPECT_EQ(motions[0].handle, 2);
  EXPECT_TRUE(motions[0].silhouettes.empty());
  EXPECT_EQ(motions[1].handle, 1);
  EXPECT_EQ(motions[1].silhouettes.size(), 2u);
}

TEST(EditPlanReport, lists_the_silhouettes) {
  EditPlan plan;
  plan.shape_id = "car-2";
  plan.kind = "edit";
  SilhouetteEdit s;
  s.handle = 1;
  s.handle_name = "body:+y";
  s.silhouette.view = "top";
  s.silhouette.points = {{0.0, 0.0}, {0.5, 0.1}, {1.0, 0.0}};
  plan.silhouettes = {s};
  const std::string text = format_edit_plan(plan, 3);
  EXPECT_NE(text.find("Silhouettes (free-form edits)"), std::string::npos) << text;
  EXPECT_NE(text.find("top view, upper outline, handle space, far side stay, 3 points"), std::string::npos) << text;
}
