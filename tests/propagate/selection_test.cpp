// Soft constraints, anchors, BFS selection and the non-adjacent subset of Eq. 6.
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/resolve_edits.h"
#include "cohandle/propagate/select_handles.h"
#include "cohandle/propagate/soft_constraints.h"
#include "propagate_fixture.h"

using namespace cohandle;
using propagate_test::make_model;

TEST(SoftConstraints, reports_conditionals_beyond_the_threshold_with_their_z_scores) {
  const HandleModel m = make_model();
  HandleConfiguration c = handle_configuration(m, 2);
  // The fixture's models satisfy every conditional exactly.
  EXPECT_TRUE(soft_constraint_violations(m, c, 3.0).empty());
  // r4 = r3 + 0.01 with residual std 0.001: z = 10 for P(r4 | r3); sz1 | r3 expects 2 r3 + 0.2.
  c[4][Dof::R] = 0.13;
  std::vector<SoftConstraintViolation> v = soft_constraint_violations(m, c, 3.0);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].conditional, 0);
  EXPECT_EQ(v[0].label, "P(wheel-front-right:radial r | wheel-front-left:radial r)");
  EXPECT_NEAR(v[0].z, 10.0, 1e-9);
  EXPECT_NEAR(v[0].expected, 0.12, 1e-15);
  EXPECT_DOUBLE_EQ(v[0].value, 0.13);
  // Below the threshold: nothing; a negative deviation has a negative z.
  c[4][Dof::R] = 0.1175;
  EXPECT_TRUE(soft_constraint_violations(m, c, 3.0).empty());
  v = soft_constraint_violations(m, c, 2.0);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NEAR(v[0].z, -2.5, 1e-9);
  // Moving the source moves the expectation: r3 = 0.13 makes P(r4|r3) (z = -12.5) and
  // P(sz1 | r3) (sz1 = 0.44 against 0.46, z = -5) violated.
  c[3][Dof::R] = 0.13;
  v = soft_constraint_violations(m, c, 3.0);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NEAR(v[0].z, -12.5, 1e-9);
  EXPECT_EQ(v[1].conditional, 2);
  EXPECT_NEAR(v[1].z, -5.0, 1e-9);
  // A handle missing from the configuration skips its conditionals.
  c[4].clear();
  EXPECT_EQ(soft_constraint_violations(m, c, 3.0).size(), 1u);
}

TEST(Selection, anchors_the_edited_handle_and_never_constrains_adjacent_handles) {
  const HandleModel m = make_model();
  const HandleConfiguration c = handle_configuration(m, 2);
  RoleSelection s = select_edit_roles(m, c, 2, {3}, 1);
  EXPECT_EQ(s.roles[3], HandleRole::UserEdited);
  EXPECT_EQ(s.roles[4], HandleRole::Anchored);  // its symmetric pair
  EXPECT_NE(s.reasons[4].find("symmetric pair"), std::string::npos);
  EXPECT_EQ(s.roles[5], HandleRole::Untouched);  // adjacent to the edited wheel
  EXPECT_EQ(s.roles[6], HandleRole::SystemSet);  // the only handle of its segment
  // The body (segment 0, no edit) is entered at body:+z, whose sz has a conditional on the
  // edited wheel's radius; its neighbours stay untouched.
  const bool middle = s.roles[1] == HandleRole::SystemSet;
  EXPECT_TRUE(middle);
  EXPECT_NE(s.reasons[1].find("'wheel-front-left:radial'"), std::string::npos) << s.reasons[1];
  EXPECT_EQ(s.roles[0], middle ? HandleRole::Untouched : HandleRole::SystemSet);
  EXPECT_EQ(s.roles[2], middle ? HandleRole::Untouched : HandleRole::SystemSet);
}

TEST(Selection, an_anchor_adjacent_to_an_edit_is_not_held) {
  HandleModel m = make_model();
  m.anchors[1] = 0;  // body:+z anchored by its neighbour body:+x
  const HandleConfiguration c = handle_configuration(m, 2);
  RoleSelection s = select_edit_roles(m, c, 2, {1}, 1);
  EXPECT_EQ(s.roles[1], HandleRole::UserEdited);
  EXPECT_EQ(s.roles[0], HandleRole::Untouched);
  EXPECT_EQ(s.roles[2], HandleRole::Untouched);
  bool told = false;
  for (const std::string& n : s.notes) told = told || n.find("the anchor 'body:+x' of 'body:+z' is not held") != std::string::npos;
  EXPECT_TRUE(told);
}

TEST(Selection, the_correlated_entry_takes_the_handle_coupled_to_the_edit_whatever_the_seed) {
  HandleModel m = make_model();
  const HandleConfiguration c = handle_configuration(m, 2);
  for (unsigned long long seed = 0; seed < 8; ++seed) {
    EXPECT_EQ(select_edit_roles(m, c, 2, {3}, seed).roles[1], HandleRole::SystemSet) << seed;
  }
  // Without the conditional P(sz1 | r3) nothing couples the body to the constrained wheels, and
  // the random rule decides.
  m.conditionals.erase(m.conditionals.begin() + 2);
  std::set<bool> entries;
  for (unsigned long long seed = 0; seed < 32; ++seed) entries.insert(select_edit_roles(m, c, 2, {3}, seed).roles[1] == HandleRole::SystemSet);
  EXPECT_EQ(entries.size(), 2u);
}

TEST(Selection, the_random_segment_entry_is_deterministic_for_a_seed) {
  const HandleModel m = make_model();
  const HandleConfiguration c = handle_configuration(m, 2);
  std::set<bool> entries;
  for (unsigned long long seed = 0; seed < 32; ++seed) {
    RoleSelection a = select_edit_roles(m, c, 2, {3}, seed, false);
    RoleSelection b = select_edit_roles(m, c, 2, {3}, seed, false);
    EXPECT_EQ(a.roles, b.roles);
    EXPECT_EQ(a.notes, b.notes);
    entries.insert(a.roles[1] == HandleRole::SystemSet);
  }
  EXPECT_EQ(entries.size(), 2u) << "over 32 seeds both entries into the body should occur";
}

// On random graphs: no two adjacent handles are both constrained, every present handle is
// reached, and the result depends on the seed only.
TEST(Selection, bfs_never_constrains_two_adjacent_handles_on_random_graphs) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    HandleModel m;
    const int n = 3 + static_cast<int>(rng() % 12);
    for (int h = 0; h < n; ++h) {
      Handle handle;
      handle.name = "part" + std::to_string(h % 3) + ":h" + std::to_string(h);
      handle.dofs = {propagate_test::stat(Dof::Tx, DofState::Free, 0, 1, 0.05)};
      HandleInstance inst;
      inst.shape = 0;
      inst.segment = h % 3;
      inst.values[Dof::Tx] = 0.1 * h;
      handle.instances.push_back(inst);
      m.handles.push_back(handle);
      m.anchors.push_back(static_cast<int>(rng() % static_cast<unsigned>(n)));
    }
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        if (rng() % 3 == 0) m.contacts.push_back({a, b, 1, a % 3 == b % 3});
      }
    }
    const HandleConfiguration c = handle_configuration(m, 0);
    const std::vector<int> user = {static_cast<int>(rng() % static_cast<unsigned>(n))};
    RoleSelection s = select_edit_roles(m, c, 0, user, trial);
    const auto adjacency = handle_adjacency(m);
    for (int a = 0; a < n; ++a) {
      EXPECT_NE(s.reasons[static_cast<std::size_t>(a)], "not reached by the search") << "trial " << trial;
      for (int b : adjacency[static_cast<std::size_t>(a)]) {
        EXPECT_FALSE(s.roles[static_cast<std::size_t>(a)] != HandleRole::Untouched &&
                     s.roles[static_cast<std::size_t>(b)] != HandleRole::Untouched)
            << "trial " << trial << ": " << a << " and " << b;
      }
    }
    EXPECT_EQ(s.roles, select_edit_roles(m, c, 0, user, trial).roles);
    const std::vector<int> subset = largest_non_adjacent_subset(m, c, user);
    EXPECT_TRUE(std::binary_search(subset.begin(), subset.end(), user[0]));
    std::set<int> in(subset.begin(), subset.end());
    for (int a : subset) {
      for (int b : adjacency[static_cast<std::size_t>(a)]) EXPECT_EQ(in.count(b), 0u) << "trial " << trial;
    }
    // Maximal: every handle outside the subset has a neighbour in it.
    for (int a = 0; a < n; ++a) {
      if (in.count(a)) continue;
      bool covered = false;
      for (int b : adjacency[static_cast<std::size_t>(a)]) covered = covered || in.count(b) > 0;
      EXPECT_TRUE(covered) << "trial " << trial << ": " << a;
    }
  }
}

TEST(Selection, largest_non_adjacent_subset_on_the_fixture) {
  const HandleModel m = make_model();
  const HandleConfiguration c = handle_configuration(m, 2);
  // Path 0-1-2 gives {0, 2}; 3-5 gives 3 (lower index); 4 and 6 are isolated.
  EXPECT_EQ(largest_non_adjacent_subset(m, c, {}), (std::vector<int>{0, 2, 3, 4, 6}));
  EXPECT_EQ(largest_non_adjacent_subset(m, c, {1, 5}), (std::vector<int>{1, 4, 5, 6}));
  // car-4 has no rear wheel.
  EXPECT_EQ(largest_non_adjacent_subset(m, handle_configuration(m, 4), {}), (std::vector<int>{0, 2, 3, 4}));
}
