// The Eq. 4 and Eq. 6 problems, and plan_task from edits to an edit plan.
#include <tuple>

#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/propagate/build_problem.h"
#include "cohandle/propagate/dof_value.h"
#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/handle_motions.h"
#include "cohandle/propagate/plan_task.h"
#include "propagate_fixture.h"

using namespace cohandle;
using propagate_test::make_model;

namespace {

ResolvedDofValue user_value(int handle, Dof dof, double before, double value) {
  ResolvedDofValue u;
  u.handle = handle;
  u.dof = dof;
  u.before = before;
  u.value = value;
  return u;
}

std::vector<HandleRole> roles(std::vector<std::pair<int, HandleRole>> set) {
  std::vector<HandleRole> r(7, HandleRole::Untouched);
  for (const auto& [h, role] : set) r[static_cast<std::size_t>(h)] = role;
  return r;
}

int variable(const PropagationProblem& p, int handle, Dof dof) {
  for (std::size_t i = 0; i < p.variables.size(); ++i) {
    if (p.variables[i].handle == handle && p.variables[i].dof == dof) return static_cast<int>(i);
  }
  return -1;
}

Edit edit(const std::string& handle, Dof dof, const nlohmann::json& v, const std::string& shape = "car-2") {
  return Edit{shape, handle, {parse_dof_target(dof, v)}, std::nullopt};
}

}  // namespace

TEST(EditProblem, fixes_user_and_anchor_dofs_and_links_system_handles_by_their_conditionals) {
  const HandleModel m = make_model();
  const HandleConfiguration c = handle_configuration(m, 2);
  // YK14's Eq. 4 as the paper states it: conditional means, the edited handle and the anchor
  // held whole, no tie-break.
  PropagationOptions o;
  o.anchor_holds = "all";
  o.targets = "mean";
  o.edited_handle = "all";
  o.stay = 0.0;
  const PropagationProblem p = build_edit_problem(
      m, c,
      roles({{1, HandleRole::UserEdited}, {3, HandleRole::Anchored}, {4, HandleRole::SystemSet}, {6, HandleRole::SystemSet}}),
      {user_value(1, Dof::Sz, 0.44, 0.46)}, o);
  EXPECT_NO_THROW(check_propagation_problem(p));
  ASSERT_EQ(p.variables.size(), 6u);  // body:+z tz sz, wheel-front-left tx r, front-right r, rear-left r
  const int sz = variable(p, 1, Dof::Sz), tz = variable(p, 1, Dof::Tz), r3 = variable(p, 3, Dof::R);
  const int r4 = variable(p, 4, Dof::R), r6 = variable(p, 6, Dof::R);
  ASSERT_TRUE(sz >= 0 && tz >= 0 && r3 >= 0 && r4 >= 0 && r6 >= 0);
  EXPECT_TRUE(p.variables[sz].fixed);
  EXPECT_DOUBLE_EQ(p.variables[sz].fixed_value, 0.46);
  EXPECT_TRUE(p.variables[tz].fixed);
  EXPECT_DOUBLE_EQ(p.variables[tz].fixed_value, 0.16);  // not edited: held where it is
  EXPECT_EQ(p.variables[r3].role, HandleRole::Anchored);
  EXPECT_TRUE(p.variables[r3].fixed);
  EXPECT_DOUBLE_EQ(p.variables[r3].fixed_value, 0.12);
  EXPECT_FALSE(p.variables[r4].fixed);
  EXPECT_EQ(p.variables[r4].lower, 0.0);  // a radius stays positive
  EXPECT_TRUE(std::isinf(p.variables[r4].upper));
  // The ranged rear wheel radius keeps its range in `on` mode.
  EXPECT_NEAR(p.variables[r6].lower, 0.182, 1e-12);
  EXPECT_NEAR(p.variables[r6].upper, 0.278, 1e-12);
  // P(r4 | r3) (system <- anchor) and P(r6 | sz1) (system <- user); P(sz1 | r3) joins two fixed
  // handles and P(sx2 | sx0) two untouched ones: left out.
  ASSERT_EQ(p.terms.size(), 2u);
  EXPECT_EQ(p.terms[0].conditional, 0);
  EXPECT_EQ(p.terms[0].label, "P(wheel-front-right:radial r | wheel-front-left:radial r)");
  EXPECT_DOUBLE_EQ(p.terms[0].weight, 1000.0);
  EXPECT_EQ(p.terms[1].conditional, 1);
  EXPECT_EQ(p.terms[1].coefficients, (std::vector<std::pair<int, double>>{{r6, 1.0}, {sz, -0.5}}));
  EXPECT_NEAR(p.terms[1].target, 0.23 - 0.5 * 0.44, 1e-15);
  EXPECT_DOUBLE_EQ(p.terms[1].weight, 500.0);
  // Solved: the rear wheel follows the body, E[r6 | sz1 = 0.46] = 0.24.
  const PropagationSolution s = propagate_test::coordinate_l1(p);
  EXPECT_NEAR(s.values[r6], 0.24, 1e-12);
  EXPECT_NEAR(s.values[r4], 0.12, 1e-12);
  EXPECT_NEAR(propagation_objective(p, s.values), 0.0, 1e-9);
}

TEST(EditProblem, an_anchor_holds_its_pose_and_its_sizes_follow_the_statistics) {
  const HandleModel m = make_model();
  const HandleConfiguration c = handle_configuration(m, 2);
  PropagationOptions o;
  o.anchor_holds = "pose";
  const PropagationProblem p = build_edit_problem(
      m, c,
      roles({{1, HandleRole::UserEdited}, {3, HandleRole::Anchored}, {4, HandleRole::SystemSet}, {6, HandleRole::SystemSet}}),
      {user_value(1, Dof::Sz, 0.44, 0.46)}, o);
  EXPECT_NO_THROW(check_propagation_problem(p));
  const int tx3 = variable(p, 3, Dof::Tx), r3 = variable(p, 3, Dof::R), r4 = variable(p, 4, Dof::R);
  ASSERT_TRUE(tx3 >= 0 && r3 >= 0 && r4 >= 0);
  EXPECT_TRUE(p.variables[tx3].fixed);   // the anchor stays where it is
  EXPECT_FALSE(p.variables[r3].fixed);   // and its radius is the system's to set
  // P(sz1 | r3) now links the user's edit to the anchor's radius.
  bool user_to_anchor = false;
  for (const PropagationTerm& t : p.terms) {
    for (const auto& [v, coefficient] : t.coefficients) user_to_anchor = user_to_anchor || v == r3;
  }
  EXPECT_TRUE(user_to_anchor);
  const PropagationSolution s = propagate_test::coordinate_l1(p);
  EXPECT_LE(propagation_objective(p, s.values), propagation_objective(p, propagation_start(p)) + 1e-12);
}

TEST(EditProblem, constraint_modes_choose_the_variables_and_their_bounds) {
  const HandleModel m = make_model();
  const HandleConfiguration c = handle_configuration(m, 2);
  const auto r = roles({{1, HandleRole::UserEdited}, {3, HandleRole::SystemSet}});
  const std::vector<ResolvedDofValue> u = {user_value(1, Dof::Sz, 0.44, 0.46)};
  PropagationOptions o;
  o.stay = 0.0;
  o.edited_handle = "all";
  // `on`: the fixed tx of the wheel is not a variable; its free r is, unbounded above.
  PropagationProblem on = build_edit_problem(m, c, r, u, o);
  EXPECT_EQ(variable(on, 3, Dof::Tx), -1);
  const int r3 = variable(on, 3, Dof::R);
  ASSERT_GE(r3, 0);
  EXPECT_TRUE(std::isinf(on.variables[r3].upper));
  ASSERT_EQ(on.terms.size(), 1u);  // P(sz1 | r3)
  EXPECT_EQ(on.terms[0].coefficients.size(), 2u);
  EXPECT_NEAR(on.terms[0].target, 0.44 - 2.0 * 0.12, 1e-15);
  // `off`: every DOF of a system handle is a variable.
  o.constraints = ConstraintsMode::Off;
  EXPECT_GE(variable(build_edit_problem(m, c, r, u, o), 3, Dof::Tx), 0);
  // `ranges`: every DOF, bounded by its range.
  o.constraints = ConstraintsMode::Ranges;
  PropagationProblem ranges = build_edit_problem(m, c, r, u, o);
  const int tx = variable(ranges, 3, Dof::Tx);
  ASSERT_GE(tx, 0);
  EXPECT_DOUBLE_EQ(ranges.variables[tx].lower, 0.25);  // std 0: the range is the value
  EXPECT_NEAR(ranges.variables[variable(ranges, 3, Dof::R)].upper, 0.12 + 3 * 0.016, 1e-12);
}

// The three target rules on a model off the regression lines: the rear wheel 0.02 above its
// conditional mean given the body, the right wheel 0.01 above the left one's.
TEST(EditProblem, conditional_targets_are_the_mean_the_change_or_the_mean_only_next_to_the_edit) {
  const HandleModel m = make_model();
  HandleConfiguration c = handle_configuration(m, 2);
  c[6][Dof::R] = 0.25;
  c[4][Dof::R] = 0.13;
  const auto r = roles({{1, HandleRole::UserEdited}, {3, HandleRole::Anchored}, {4, HandleRole::SystemSet}, {6, HandleRole::SystemSet}});
  const std::vector<ResolvedDofValue> u = {user_value(1, Dof::Sz, 0.44, 0.46)};
  const auto solve = [&](const std::string& targets) {
    PropagationOptions o;
    o.anchor_holds = "all";
    o.targets = targets;
    const PropagationProblem p = build_edit_problem(m, c, r, u, o);
    EXPECT_NO_THROW(check_propagation_problem(p));
    const PropagationSolution s = propagate_test::coordinate_l1(p);
    return std::pair{s.values[static_cast<std::size_t>(variable(p, 6, Dof::R))],
                     s.values[static_cast<std::size_t>(variable(p, 4, Dof::R))]};
  };
  // mean: both go to their regression lines, E[r6 | sz1 = 0.46] = 0.24 and E[r4 | r3] = 0.12.
  auto [r6, r4] = solve("mean");
  EXPECT_NEAR(r6, 0.24, 1e-12);
  EXPECT_NEAR(r4, 0.12, 1e-12);
  // change: both keep their deviations; r6 moves by 0.5 · 0.02, r4 (its source held) stays.
  std::tie(r6, r4) = solve("change");
  EXPECT_NEAR(r6, 0.26, 1e-12);
  EXPECT_NEAR(r4, 0.13, 1e-12);
  // edit-mean: the rear wheel, coupled to the edited sz, goes to its conditional mean; the right
  // wheel, coupled only to the held anchor, keeps its value.
  std::tie(r6, r4) = solve("edit-mean");
  EXPECT_NEAR(r6, 0.24, 1e-12);
  EXPECT_NEAR(r4, 0.13, 1e-12);
}

TEST(EditProblem, stay_holds_a_free_dof_no_statistic_reaches_and_edited_handle_frees_what_the_user_did_not_set) {
  const HandleModel m = make_model();
  const HandleConfiguration c = handle_configuration(m, 2);
  // body:-x is system-set, but its only conditional is on the untouched body:+x.
  const auto r = roles({{1, HandleRole::UserEdited}, {2, HandleRole::SystemSet}});
  const std::vector<ResolvedDofValue> u = {user_value(1, Dof::Sz, 0.44, 0.46)};
  PropagationOptions o;
  o.constraints = ConstraintsMode::Ranges;
  o.stay = 0.0;
  PropagationProblem p = build_edit_problem(m, c, r, u, o);
  const int sx2 = variable(p, 2, Dof::Sx);
  ASSERT_GE(sx2, 0);
  for (const PropagationTerm& t : p.terms) {
    for (const auto& [v, coefficient] : t.coefficients) EXPECT_NE(v, sx2) << t.label;
  }
  o.stay = 1e-3;
  p = build_edit_problem(m, c, r, u, o);
  int stays = 0;
  for (const PropagationTerm& t : p.terms) {
    if (t.coefficients.size() != 1 || t.coefficients[0].first != sx2) continue;
    ++stays;
    EXPECT_EQ(t.kind, TermKind::Proximity);
    EXPECT_EQ(t.label, "stay(body:-x sx)");
    EXPECT_DOUBLE_EQ(t.target, 0.34);
    EXPECT_DOUBLE_EQ(t.weight, 1e-3 / 0.03);  // relative to the DOF's marginal 1/σ
  }
  EXPECT_EQ(stays, 1);
  EXPECT_NEAR(propagate_test::coordinate_l1(p).values[static_cast<std::size_t>(sx2)], 0.34, 1e-12);
  // The edited body:+z: its tz, which the user did not set, is the system's with user-dofs and
  // held with all; its sz is the user's in both.
  const int tz = variable(p, 1, Dof::Tz);
  ASSERT_GE(tz, 0);
  EXPECT_FALSE(p.variables[static_cast<std::size_t>(tz)].fixed);
  EXPECT_TRUE(p.variables[static_cast<std::size_t>(variable(p, 1, Dof::Sz))].fixed);
  o.edited_handle = "all";
  p = build_edit_problem(m, c, r, u, o);
  EXPECT_TRUE(p.variables[static_cast<std::size_t>(variable(p, 1, Dof::Tz))].fixed);
}

TEST(AlterProblem, takes_the_subset_its_conditionals_marginals_and_free_form_proximity) {
  HandleModel m = make_model();
  m.handles[2].family = SurfaceFamily::FreeForm;
  const HandleConfiguration c = handle_configuration(m, 0);
  PropagationOptions o;
  o.lambda = 2.0;
  const std::vector<int> subset = {0, 2, 3, 4, 6};
  const PropagationProblem p = build_alter_problem(m, c, 0, subset, {}, o);
  EXPECT_NO_THROW(check_propagation_problem(p));
  ASSERT_EQ(p.variables.size(), 5u);  // sx0, sx2, r3, r4, r6 (the tx are fixed DOFs)
  int conditionals = 0, marginals = 0, proximity = 0;
  for (const PropagationTerm& t : p.terms) {
    conditionals += t.kind == TermKind::Conditional;
    marginals += t.kind == TermKind::Marginal;
    if (t.kind == TermKind::Proximity) {
      ++proximity;
      EXPECT_DOUBLE_EQ(t.weight, 2.0 / 4);  // λ over the 4 other models
      EXPECT_EQ(t.coefficients.at(0).first, variable(p, 2, Dof::Sx));
    }
  }
  EXPECT_EQ(conditionals, 2);  // P(r4 | r3), P(sx2 | sx0): both ends in the subset
  EXPECT_EQ(marginals, 5);
  EXPECT_EQ(proximity, 4);     // body:-x sx against car-1..car-4
  o.lambda = 0;
  EXPECT_EQ(build_alter_problem(m, c, 0, subset, {}, o).terms.size(), 7u);
  // With a user value that handle is fixed and the rest still free.
  const PropagationProblem u = build_alter_problem(m, c, 0, {1, 4, 5, 6}, {user_value(1, Dof::Sz, 0.40, 0.42)}, o);
  EXPECT_TRUE(u.variables[variable(u, 1, Dof::Sz)].fixed);
  EXPECT_FALSE(u.variables[variable(u, 6, Dof::R)].fixed);
}

TEST(PlanTask, an_edit_sets_the_coupled_handles_and_reports_provenance_and_soft_constraints) {
  const HandleModel m = make_model();
  EditTask task;
  task.index = 0;
  task.shape_id = "car-2";
  task.edits = {edit("body:+z", Dof::Sz, "+0.02")};
  PropagationOptions o;
  const EditPlan plan = plan_task(m, propagate_test::shape_ids(), task, o, 5, propagate_test::coordinate_l1, "test");
  EXPECT_EQ(plan.kind, "edit");
  EXPECT_EQ(plan.constraints, "on");
  EXPECT_EQ(plan.status, "converged");
  EXPECT_TRUE(plan.converged);
  ASSERT_EQ(plan.user_values.size(), 1u);
  EXPECT_NEAR(plan.user_values[0].value, 0.46, 1e-12);
  ASSERT_EQ(plan.handles.size(), 7u);
  const PlannedHandle& body = plan.handles[1];
  EXPECT_EQ(body.role, HandleRole::UserEdited);
  EXPECT_NEAR(body.values.at("sz"), 0.46, 1e-12);
  EXPECT_DOUBLE_EQ(body.before.at("sz"), 0.44);
  // Its anchor body:-x touches it, so it is not held; the search leaves both neighbours free.
  EXPECT_EQ(plan.handles[2].role, HandleRole::Untouched);
  EXPECT_EQ(plan.handles[0].role, HandleRole::Untouched);
  bool told = false;
  for (const std::string& n : plan.notes) told = told || n.find("is not held") != std::string::npos;
  EXPECT_TRUE(told);
  // The rear wheel is alone in its segment: set by the system, through P(r6 | sz1).
  const PlannedHandle& rear = plan.handles[6];
  EXPECT_EQ(rear.role, HandleRole::SystemSet);
  EXPECT_NEAR(rear.values.at("r"), 0.24, 1e-12);
  EXPECT_DOUBLE_EQ(rear.before.at("r"), 0.23);
  ASSERT_EQ(rear.provenance.count("r"), 1u);
  const TermProvenance& why = rear.provenance.at("r").at(0);
  EXPECT_EQ(why.label, "P(wheel-rear-left:radial r | body:+z sz)");
  EXPECT_NEAR(why.residual_before, -0.01, 1e-12);
  EXPECT_NEAR(why.residual_after, 0.0, 1e-12);
  EXPECT_LE(plan.objective, plan.objective_before);
  EXPECT_TRUE(plan.violations_before.empty());
  // Untouched handles keep their values.
  EXPECT_EQ(plan.handles[0].values, plan.handles[0].before);
}

TEST(PlanTask, style_transfer_moves_the_model_toward_the_collection) {
  const HandleModel m = make_model();
  EditTask task;
  task.kind = TaskKind::Alter;
  task.index = 1;
  task.shape_id = "car-0";
  const EditPlan plan = plan_task(m, propagate_test::shape_ids(), task, PropagationOptions{}, 1,
                                  propagate_test::coordinate_l1, "test");
  EXPECT_EQ(plan.kind, "alter");
  EXPECT_LT(plan.objective, plan.objective_before);
  // The rear wheel's only statistic in the subset is its marginal: it goes to the mean.
  EXPECT_EQ(plan.handles[6].role, HandleRole::SystemSet);
  EXPECT_NEAR(plan.handles[6].values.at("r"), 0.23, 1e-12);
  EXPECT_EQ(plan.handles[1].role, HandleRole::Untouched);  // adjacent to body:+x and body:-x
  EXPECT_NE(plan.notes.back().find("style transfer"), std::string::npos);
}

TEST(PlanTask, errors_name_the_task_and_the_solver) {
  const HandleModel m = make_model();
  EditTask task;
  task.index = 3;
  task.shape_id = "car-9";
  task.edits = {edit("body:+z", Dof::Sz, 0.5, "car-9")};
  try {
    plan_task(m, propagate_test::shape_ids(), task, PropagationOptions{}, 1, propagate_test::coordinate_l1, "test");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tasks[3] (edit on 'car-9'): model 'car-9' is not in the collection"),
              std::string::npos)
        << e.what();
  }
  task.shape_id = "car-2";
  task.edits = {edit("body:+z", Dof::Sz, 0.5)};
  auto broken = [](const PropagationProblem& p) {
    PropagationSolution s = propagate_test::coordinate_l1(p);
    for (std::size_t i = 0; i < s.values.size(); ++i) {
      if (p.variables[i].fixed) s.values[i] += 1.0;
    }
    return s;
  };
  try {
    plan_task(m, propagate_test::shape_ids(), task, PropagationOptions{}, 1, broken, "test-broken");
    FAIL() << "no error";
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "test-broken");
    EXPECT_NE(e.message().find("is fixed at"), std::string::npos) << e.message();
  }
}

TEST(PlanTask, its_constrained_handles_become_deformer_motions_with_user_edits_last) {
  const HandleModel m = make_model();
  EditTask task;
  task.shape_id = "car-2";
  task.edits = {edit("body:+z", Dof::Sz, "+0.02"), edit("wheel-front-left:radial", Dof::R, 0.13)};
  const EditPlan plan = plan_task(m, propagate_test::shape_ids(), task, PropagationOptions{}, 5,
                                  propagate_test::coordinate_l1, "test");
  const std::vector<HandleMotion> motions = handle_motions(plan);
  std::size_t constrained = 0;
  for (const PlannedHandle& p : plan.handles) constrained += p.role != HandleRole::Untouched;
  ASSERT_EQ(motions.size(), constrained);
  ASSERT_GE(motions.size(), 3u);
  // The user's handles come last, in the order of their edits.
  EXPECT_EQ(motions[motions.size() - 2].handle, 1);
  EXPECT_EQ(motions.back().handle, 3);
  EXPECT_EQ(motions.back().role, HandleRole::UserEdited);
  EXPECT_DOUBLE_EQ(motions.back().before.at(Dof::R), 0.12);
  EXPECT_DOUBLE_EQ(motions.back().after.at(Dof::R), 0.13);
  for (const HandleMotion& motion : motions) EXPECT_NE(motion.role, HandleRole::Untouched);
  // The rear wheel, set by the system, moves with the body.
  const auto rear = std::find_if(motions.begin(), motions.end(), [](const HandleMotion& x) { return x.handle == 6; });
  ASSERT_NE(rear, motions.end());
  EXPECT_NEAR(rear->after.at(Dof::R), 0.24, 1e-12);
}
