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
