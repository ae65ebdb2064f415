#include "cohandle/learn/conditionals.h"

#include <cmath>

#include <gtest/gtest.h>

#include "cohandle/learn/dof_statistics.h"

using namespace cohandle;

namespace {

// A handle with one instance per model carrying the given values of one DOF.
Handle handle_with(Dof dof, const std::vector<double>& values, int first_shape = 0) {
  Handle h;
  for (std::size_t m = 0; m < values.size(); ++m) {
    HandleInstance inst;
    inst.shape = first_shape + static_cast<int>(m);
    inst.values[dof] = values[m];
    h.instances.push_back(inst);
  }
  compute_handle_dofs(h, LearnOptions{});
  return h;
}

}  // namespace

TEST(Conditionals, linear_coupling_gives_its_slope_and_no_residual) {
  std::vector<double> x, y;
  for (int m = 0; m < 10; ++m) {
    x.push_back(0.5 + 0.1 * m);
    y.push_back(2.0 * x.back() + 1.0);
  }
  const std::vector<Handle> handles{handle_with(Dof::Tx, y), handle_with(Dof::Tx, x)};
  const std::vector<Conditional> c = learn_conditionals(handles, LearnOptions{}, 1);
  ASSERT_EQ(c.size(), 2u);
  const Conditional& y_given_x = c[0].dependent_handle == 0 ? c[0] : c[1];
  EXPECT_NEAR(y_given_x.slope, 2.0, 1e-12);
  EXPECT_NEAR(y_given_x.residual_std, 0.0, 1e-7);  // sqrt(1 - rho^2) of a rounded rho
  EXPECT_NEAR(y_given_x.correlation, 1.0, 1e-12);
  EXPECT_NEAR(y_given_x.mean_dependent + y_given_x.slope * (1.0 - y_given_x.mean_source), 3.0, 1e-12);
  EXPECT_EQ(y_given_x.count, 10);
}

TEST(Conditionals, constant_or_rarely_shared_handles_give_none) {
  std::vector<double> x{0.1, 0.3, 0.2, 0.5, 0.4, 0.6};
  const std::vector<double> constant(6, 0.25);
  EXPECT_TRUE(learn_conditionals({handle_with(Dof::Tx, x), handle_with(Dof::Tx, constant)}, {}, 1).empty());
  // Overlapping in 3 models only: below min_shared_models.
  EXPECT_TRUE(learn_conditionals({handle_with(Dof::Tx, x), handle_with(Dof::Tx, x, 3)}, {}, 1).empty());
}

TEST(Conditionals, weak_or_chance_correlations_are_dropped) {
  // rho about 0.3 on 8 models: neither strong nor significant.
  const std::vector<double> a{0.1, 0.9, 0.3, 0.7, 0.2, 0.8, 0.4, 0.6};
  const std::vector<double> b{0.5, 0.9, 0.1, 0.3, 0.8, 0.2, 0.7, 0.6};
  EXPECT_TRUE(learn_conditionals({handle_with(Dof::Tx, a), handle_with(Dof::Tx, b)}, {}, 1).empty());
  // Strong on 4 models, but 4 points cannot make it significant at 0.05 / tests unless near 1.
  LearnOptions o;
  o.min_correlation = 0.0;
  const std::vector<double> c{0.1, 0.2, 0.3, 0.4}, d{0.12, 0.35, 0.22, 0.41};
  EXPECT_TRUE(learn_conditionals({handle_with(Dof::Tx, c), handle_with(Dof::Tx, d)}, o, 1).empty());
}

TEST(Conditionals, at_most_the_configured_number_per_handle_strongest_first) {
  std::vector<Handle> handles;
  std::vector<double> base;
  for (int m = 0; m < 12; ++m) base.push_back(std::sin(1.3 * m));
  handles.push_back(handle_with(Dof::Tx, base));
  for (int k = 1; k <= 4; ++k) {
    std::vector<double> v;
    for (int m = 0; m < 12; ++m) v.push_back(base[m] + 0.02 * k * std::cos(2.1 * m));  // noisier with k
    handles.push_back(handle_with(Dof::Tx, v));
  }
  LearnOptions o;
  o.max_conditionals_per_dof = 2;
  const std::vector<Conditional> c = learn_conditionals(handles, o, 2);
  // Besides the cap, the relation forest's edges are kept: at most one more per forest edge.
  const RelationForest forest = relation_forest(c, o.identity_tolerance);
  std::vector<int> per(handles.size(), 0), in_forest(handles.size(), 0);
  for (const Conditional& x : c) ++per[x.dependent_handle];
  for (const auto* list : {&forest.significant, &forest.identities}) {
    for (int k : *list) ++in_forest[c[k].dependent_handle];
  }
  for (std::size_t h = 0; h < handles.size(); ++h) EXPECT_LE(per[h], 2 + in_forest[h]) << h;
  EXPECT_GE(per[0], 2);
  for (std::size_t k = 1; k < c.size(); ++k) EXPECT_GE(std::abs(c[k - 1].correlation), std::abs(c[k].correlation));
  // The two kept for handle 0 are its two closest followers (k = 1, 2).
  for (const Conditional& x : c) {
    if (x.dependent_handle == 0) {
      EXPECT_LE(x.source_handle, 2);
    }
  }
}

namespace {

Conditional edge(int dependent, Dof dd, int source, Dof sd, double rho) {
  Conditional c;
  c.dependent_handle = dependent;
  c.dependent_dof = dd;
  c.source_handle = source;
  c.source_dof = sd;
  c.correlation = rho;
  return c;
}

}  // namespace

TEST(RelationForest, keeps_one_edge_per_newly_linked_pair_and_splits_identities) {
  // Strongest first: three equal radii (identities), then a coupling of one of them with a span,
  // then statistics implied by those already taken.
  const std::vector<Conditional> c = {
      edge(1, Dof::R, 0, Dof::R, 1.0),      // 0: identity, 0r-1r
      edge(0, Dof::R, 1, Dof::R, 1.0),      // 1: the same pair the other way: left out
      edge(2, Dof::R, 0, Dof::R, 0.9999),   // 2: identity, 0r-2r
      edge(2, Dof::R, 1, Dof::R, 0.9999),   // 3: implied by 0 and 2: left out
      edge(3, Dof::Sx, 1, Dof::R, 0.98),    // 4: relation, links 3sx
      edge(3, Dof::Sx, 2, Dof::R, 0.97),    // 5: implied: left out
      edge(4, Dof::Tz, 3, Dof::Sx, -0.9),   // 6: relation (negative correlation counts by rho^2)
  };
  const RelationForest f = relation_forest(c, 0.01);
  EXPECT_EQ(f.identities, (std::vector<int>{0, 2}));
  EXPECT_EQ(f.significant, (std::vector<int>{4, 6}));
  // With no tolerance every forest edge is a relation; the forest itself does not change.
  const RelationForest all = relation_forest(c, 0.0);
  EXPECT_EQ(all.identities, (std::vector<int>{0}));
  EXPECT_EQ(all.significant, (std::vector<int>{2, 4, 6}));
  EXPECT_TRUE(relation_forest({}, 0.01).significant.empty());
}

TEST(RelationForest, learned_list_keeps_forest_edges_beyond_the_cap) {
  // Six handles whose Tx follow one signal with growing noise: with a cap of 1 per DOF the
  // forest still spans all six variables (five edges), so every handle stays linked.
  std::vector<Handle> handles;
  std::vector<double> base;
  for (int m = 0; m < 16; ++m) base.push_back(std::sin(0.9 * m) + 0.1 * m);
  for (int k = 0; k < 6; ++k) {
    std::vector<double> v;
    for (int m = 0; m < 16; ++m) v.push_back(base[m] + 0.01 * k * std::cos(1.7 * m + k));
    handles.push_back(handle_with(Dof::Tx, v));
  }
  LearnOptions o;
  o.max_conditionals_per_dof = 1;
  o.identity_tolerance = 0.0;
  const std::vector<Conditional> c = learn_conditionals(handles, o, 1);
  const RelationForest f = relation_forest(c, o.identity_tolerance);
  EXPECT_EQ(f.significant.size() + f.identities.size(), 5u);
}
