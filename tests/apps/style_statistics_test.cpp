// transfer_statistics: another collection's statistics on a model's own handles.
#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/propagate/style_transfer.h"

using namespace cohandle;

namespace {

Handle handle(const std::string& name, double tx_mean, double rx_mean) {
  Handle h;
  h.name = name;
  DofStatistics tx, rx;
  tx.dof = Dof::Tx;
  tx.mean = tx_mean;
  tx.std = 0.1;
  rx.dof = Dof::Rx;
  rx.mean = rx_mean;
  h.dofs = {tx, rx};
  return h;
}

Conditional conditional(int dependent, Dof dependent_dof, int source, Dof source_dof, double slope) {
  Conditional c;
  c.dependent_handle = dependent;
  c.dependent_dof = dependent_dof;
  c.source_handle = source;
  c.source_dof = source_dof;
  c.slope = slope;
  return c;
}

}  // namespace

TEST(StyleStatistics, matched_handles_take_the_other_collections_statistics_but_not_its_angles) {
  HandleModel own, other;
  own.category = "cars";
  other.category = "kenney-cars";
  own.handles = {handle("body:+x", 0.0, 90.0), handle("housing:+x", 0.1, 0.0), handle("wheel:radial", 0.2, 0.0)};
  other.handles = {handle("wheel:radial", 0.25, 0.0), handle("spoiler:+y", 0.3, 0.0), handle("body:+x", 0.05, -90.0)};
  own.conditionals = {conditional(0, Dof::Tx, 2, Dof::Tx, 1.0), conditional(1, Dof::Tx, 0, Dof::Tx, 2.0),
                      conditional(0, Dof::Rx, 2, Dof::Tx, 3.0)};
  other.conditionals = {conditional(2, Dof::Tx, 0, Dof::Tx, 0.5), conditional(2, Dof::Rx, 0, Dof::Tx, 7.0),
                        conditional(1, Dof::Tx, 0, Dof::Tx, 9.0)};
  const StyleCorrespondence c = match_style_handles(own, other);
  EXPECT_EQ(c.target_of, (std::vector<int>{2, -1, 0}));
  EXPECT_EQ(c.matched, 2);
  EXPECT_EQ(c.unmatched, (std::vector<std::string>{"housing:+x"}));
  const HandleModel styled = transfer_statistics(own, other, c);
  EXPECT_DOUBLE_EQ(styled.handles[0].dofs[0].mean, 0.05);  // body tx: the other's
  EXPECT_DOUBLE_EQ(styled.handles[0].dofs[1].mean, 90.0);  // body rx: its own
  EXPECT_DOUBLE_EQ(styled.handles[1].dofs[0].mean, 0.1);   // unmatched housing: its own
  EXPECT_DOUBLE_EQ(styled.handles[2].dofs[0].mean, 0.25);
  // Conditionals: the other's between matched translation DOFs (remapped: body tx | wheel tx),
  // then the own ones involving the unmatched handle or an angle.
  ASSERT_EQ(styled.conditionals.size(), 3u);
  EXPECT_EQ(styled.conditionals[0].dependent_handle, 0);
  EXPECT_EQ(styled.conditionals[0].source_handle, 2);
  EXPECT_DOUBLE_EQ(styled.conditionals[0].slope, 0.5);
  EXPECT_DOUBLE_EQ(styled.conditionals[1].slope, 2.0);
  EXPECT_DOUBLE_EQ(styled.conditionals[2].slope, 3.0);
  EXPECT_EQ(styled.handles.size(), own.handles.size());
  HandleModel planes;
  planes.category = "airplanes";
  planes.handles = {handle("fin:+y", 0, 0)};
  EXPECT_THROW(match_style_handles(own, planes), InputError);
}

// With `standing_of`, a model keeps its standing: a DOF's target is the other collection's mean
// plus the model's own z-score times the other's spread, and every conditional passes through
// the model's values, so that a transfer onto its own collection asks for no change.
TEST(StyleStatistics, a_transfer_that_keeps_the_standing_moves_a_model_by_its_z_score) {
  HandleModel own, other;
  own.category = other.category = "cars";
  own.handles = {handle("body:+x", 0.0, 90.0), handle("wheel:radial", 0.2, 0.0)};
  other.handles = {handle("wheel:radial", 0.3, 0.0), handle("body:+x", 0.0, 90.0)};
  other.handles[0].dofs[0].std = 0.05;  // the other collection's wheels: mean 0.3, spread 0.05
  other.handles[0].dofs[0].range_min = 0.15;
  other.handles[0].dofs[0].range_max = 0.45;
  for (int shape : {0, 1}) {
    HandleInstance body, wheel;
    body.shape = wheel.shape = shape;
    body.values = {{Dof::Tx, shape == 0 ? 0.05 : -0.05}, {Dof::Rx, 90.0}};
    wheel.values = {{Dof::Tx, shape == 0 ? 0.4 : 0.0}, {Dof::Rx, 0.0}};  // model 0: 2 sigma above the own mean
    own.handles[0].instances.push_back(body);
    own.handles[1].instances.push_back(wheel);
  }
  // The other's body tx given its wheel tx (the other's handles 1 and 0).
  Conditional body_given_wheel = conditional(1, Dof::Tx, 0, Dof::Tx, 0.5);
  body_given_wheel.mean_dependent = 0.0;
  body_given_wheel.mean_source = 0.3;
  body_given_wheel.residual_std = 0.01;
  other.conditionals = {body_given_wheel};
  const StyleCorrespondence c = match_style_handles(own, other);
  const HandleModel kept = transfer_statistics(own, other, c, 0);
  const DofStatistics& wheel_tx = kept.handles[1].dofs[0];
  EXPECT_NEAR(wheel_tx.mean, 0.3 + 2.0 * 0.05, 1e-12);  // the same z-score, +2, in the other collection
  EXPECT_NEAR(wheel_tx.range_min, 0.15 + 0.1, 1e-12);
  EXPECT_NEAR(wheel_tx.range_max, 0.45 + 0.1, 1e-12);
  // Body tx has spread 0.1 in both: +0.5 sigma in its own, +0.5 sigma in the other's (mean 0).
  EXPECT_NEAR(kept.handles[0].dofs[0].mean, 0.05, 1e-12);
  // The conditional passes through the model's values (body 0.05 at wheel 0.4).
  bool found = false;
  for (const Conditional& k : kept.conditionals) {
    if (k.dependent_handle != 0 || k.source_handle != 1 || k.dependent_dof != Dof::Tx) continue;
    found = true;
    EXPECT_NEAR(k.mean_dependent + k.slope * (0.4 - k.mean_source), 0.05, 1e-12);
    EXPECT_DOUBLE_EQ(k.residual_std, 0.01);
  }
  EXPECT_TRUE(found);
  // Without it (YK14 Eq. 6 as written) the model is drawn to the other's most likely values.
  const HandleModel likely = transfer_statistics(own, other, c);
  EXPECT_DOUBLE_EQ(likely.handles[1].dofs[0].mean, 0.3);
  // Onto its own collection, keeping the standing asks for no change at all.
  const HandleModel self = transfer_statistics(own, own, match_style_handles(own, own), 1);
  EXPECT_NEAR(self.handles[1].dofs[0].mean, 0.0, 1e-12);
  EXPECT_NEAR(self.handles[0].dofs[0].mean, -0.05, 1e-12);
}
