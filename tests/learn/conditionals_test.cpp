#include "cohandle/learn/conditionals.h"

#include <cmath>

#include <gtest/gtest.h>

#include "cohandle/error.h"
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

// A planar handle with outward normal `normal` and the given DOF means.
Handle plane_handle(const Eigen::Vector3d& normal, const std::vector<std::pair<Dof, double>>& means) {
  Handle h;
  h.family = SurfaceFamily::Plane;
  h.normal = normal.normalized();
  for (const auto& [dof, mean] : means) {
    DofStatistics d;
    d.dof = dof;
    d.mean = mean;
    h.dofs.push_back(d);
  }
  return h;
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
  // Within one part a looser tolerance applies: the coupling of 3sx with 1r (1 - rho^2 = 0.04)
  // becomes an identity once both sit on one segment.
  std::vector<Conditional> within = c;
  within[4].same_segment = true;
  const RelationForest part = relation_forest(within, 0.01, 0.05);
  EXPECT_EQ(part.identities, (std::vector<int>{0, 2, 4}));
  EXPECT_EQ(part.significant, (std::vector<int>{6}));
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

TEST(RelationForest, mirror_images_orientations_and_shared_primitive_axes_are_identities) {
  // Handles 0 and 1 are mirror images (left and right wheels); 2 and 3 are planar faces of one
  // box, 2 facing +x, 3 facing +y, so both planes contain z; 4 faces +z.
  std::vector<Conditional> c = {
      edge(1, Dof::Tx, 0, Dof::Tx, -0.99),  // 0: mirrored tx, sign flipped: one quantity
      edge(2, Dof::Rz, 2, Dof::Tx, 0.97),   // 1: within one part, a rotation on one side
      edge(3, Dof::Tz, 2, Dof::Tz, 0.96),   // 2: both faces' centres along z, an axis in both planes
      edge(4, Dof::Sx, 2, Dof::Sz, 0.95),   // 3: different DOFs: a relation
      edge(4, Dof::Tz, 3, Dof::Tz, 0.94),   // 4: z is not in the plane of 4 (it faces +z): a relation
      edge(1, Dof::R, 0, Dof::Sy, 0.93),    // 5: mirror images but different DOFs: a relation
  };
  for (int k : {1, 2, 3, 4}) c[static_cast<std::size_t>(k)].same_segment = true;
  for (int k : {2, 3, 4}) c[static_cast<std::size_t>(k)].same_primitive = true;
  RelationForestOptions none;
  const RelationForest plain = relation_forest(c, none);
  EXPECT_TRUE(plain.identities.empty());
  EXPECT_EQ(plain.significant, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  // The plain overload is the options one without the rules.
  EXPECT_EQ(relation_forest(c, 0.01).significant, plain.significant);

  RelationForestOptions rules;
  rules.symmetric_pair = {1, 0, -1, -1, -1};
  rules.orientation_within_segment = true;
  rules.plane_normal = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                        Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  const RelationForest f = relation_forest(c, rules);
  EXPECT_EQ(f.identities, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(f.significant, (std::vector<int>{3, 4, 5}));
  // A face turned by more than in_plane_deg out of the axis no longer shares it.
  rules.plane_normal[3] = Eigen::Vector3d(0, std::cos(0.3), std::sin(0.3));  // 17 degrees towards z
  EXPECT_EQ(relation_forest(c, rules).identities, (std::vector<int>{0, 1}));
  rules.in_plane_deg = 20.0;
  EXPECT_EQ(relation_forest(c, rules).identities, (std::vector<int>{0, 1, 2}));
  // Only the same primitive counts: two boxes of one segment have different centres.
  c[2].same_primitive = false;
  EXPECT_EQ(relation_forest(c, rules).identities, (std::vector<int>{0, 1}));
  rules.in_plane_deg = 90.0;
  EXPECT_THROW(relation_forest(c, rules), InputError);
}

TEST(RelationForest, cross_axis_placements_between_parts_enter_and_rank_last) {
  // Handle 0's sz is a size along z; the other handles belong to other parts unless marked.
  std::vector<Conditional> c = {
      edge(7, Dof::Tx, 0, Dof::Sz, 0.9999),  // 0: cross-axis, but an identity: first pass
      edge(1, Dof::Tx, 0, Dof::Sz, 0.99),    // 1: centre along x with a span along z: deferred
      edge(2, Dof::Sx, 0, Dof::Sz, 0.97),    // 2: two sizes
      edge(1, Dof::Tx, 2, Dof::Sx, 0.96),    // 3: centre and span along one axis
      edge(3, Dof::Tz, 0, Dof::R, 0.95),     // 4: a radius has no axis: first pass
      edge(4, Dof::Ty, 0, Dof::Sz, 0.94),    // 5: within one part: first pass
      edge(5, Dof::Tx, 0, Dof::Ry, 0.90),    // 6: a centre with an angle: deferred
      edge(6, Dof::Sy, 0, Dof::Sz, 0.85),    // 7: two sizes
  };
  c[5].same_segment = true;
  RelationForestOptions o;
  const RelationForest plain = relation_forest(c, o);
  EXPECT_EQ(plain.identities, (std::vector<int>{0}));
  EXPECT_EQ(plain.significant, (std::vector<int>{1, 2, 4, 5, 6, 7}));  // 3 implied by 1 and 2
  o.cross_axis_placements_last = true;
  const RelationForest last = relation_forest(c, o);
  EXPECT_EQ(last.identities, (std::vector<int>{0}));
  // 1 is implied by 2 and 3 once it comes last; 6 still links 5tx, after every other relation.
  EXPECT_EQ(last.significant, (std::vector<int>{2, 3, 4, 5, 7, 6}));
  // Every placement last: sizes and angles first (2, 7), then the relations with a centre,
  // within one part as well (5), strongest first; 3 is now implied by 1 and 2.
  o.cross_axis_placements_last = false;
  o.placements_last = true;
  const RelationForest placements = relation_forest(c, o);
  EXPECT_EQ(placements.identities, (std::vector<int>{0}));
  EXPECT_EQ(placements.significant, (std::vector<int>{2, 7, 1, 4, 5, 6}));
}

TEST(RelationForest, sizes_of_two_parts_are_one_quantity_only_when_their_values_agree) {
  // All within the identity tolerance (1 - rho^2 <= 0.01).
  auto sized = [](int dependent, Dof dd, double mean_dependent, int source, Dof sd, double mean_source) {
    Conditional c = edge(dependent, dd, source, sd, 0.999);
    c.mean_dependent = mean_dependent;
    c.mean_source = mean_source;
    return c;
  };
  const std::vector<Conditional> c = {
      sized(0, Dof::R, 0.10, 1, Dof::R, 0.102),   // 0: two copies of a wheel: one quantity
      sized(2, Dof::Sy, 0.23, 0, Dof::R, 0.10),   // 1: a housing 1.15 times its wheel: a relation
      sized(3, Dof::Sy, 0.20, 1, Dof::R, 0.101),  // 2: a span across a wheel, twice its radius: one quantity
      sized(4, Dof::Sx, 0.50, 2, Dof::Sz, 0.23),  // 3: spans along two axes: not compared
      sized(5, Dof::Tx, 0.30, 4, Dof::Tx, 0.60),  // 4: centres: not compared
      sized(6, Dof::Sz, 0.40, 4, Dof::Sz, 0.80),  // 5: within one part: not compared
  };
  std::vector<Conditional> within = c;
  within[5].same_segment = true;
  RelationForestOptions o;
  EXPECT_EQ(relation_forest(within, o).identities, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  o.size_agreement = 0.05;
  const RelationForest f = relation_forest(within, o);
  EXPECT_EQ(f.identities, (std::vector<int>{0, 2, 3, 4, 5}));
  EXPECT_EQ(f.significant, (std::vector<int>{1}));
  // Between two parts the last one is compared too, and its means differ.
  EXPECT_EQ(relation_forest(c, o).significant, (std::vector<int>{1, 5}));
  o.size_agreement = 1.5;
  EXPECT_THROW(relation_forest(c, o), InputError);
}

TEST(RelationForest, spans_along_a_planar_handles_normal_are_no_edges) {
  // Handle 0 faces +y: its sy is its thickness. Handle 1 faces +z.
  const std::vector<Conditional> c = {
      edge(0, Dof::Sy, 2, Dof::Sx, 0.99),  // 0: 0's thickness: left out
      edge(2, Dof::Sx, 1, Dof::Sz, 0.98),  // 1: 1's thickness, on the source side: left out
      edge(0, Dof::Sx, 2, Dof::Sx, 0.97),  // 2: 0's span in its plane: an edge
      edge(0, Dof::Ty, 1, Dof::Tz, 0.96),  // 3: centres along the normals are positions: an edge
      edge(0, Dof::Sy, 1, Dof::Sy, 0.95),  // 4: left out (0's thickness)
  };
  RelationForestOptions o;
  EXPECT_EQ(relation_forest(c, o).significant, (std::vector<int>{0, 1, 2, 3, 4}));
  o.thickness_axis = {1, 2};  // handle 2 is not listed: no thickness
  EXPECT_EQ(relation_forest(c, o).significant, (std::vector<int>{2, 3}));
  o.thickness_axis = {-1, -1, -1};
  EXPECT_EQ(relation_forest(c, o).significant, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(RelationForest, centres_along_a_planar_handles_normal_are_no_edges) {
  // Handle 0 faces +y: its ty is its box's centre plus half the box's height. Handle 1 faces +z.
  const std::vector<Conditional> c = {
      edge(0, Dof::Ty, 2, Dof::Sy, 0.99),  // 0: 0's centre along its normal: left out
      edge(2, Dof::Sx, 1, Dof::Tz, 0.98),  // 1: 1's centre along its normal, as the source: left out
      edge(0, Dof::Tx, 2, Dof::Sx, 0.97),  // 2: 0's centre in its plane: an edge
      edge(0, Dof::Sx, 1, Dof::Ty, 0.96),  // 3: 1's centre in its plane: an edge
      edge(0, Dof::Sy, 1, Dof::Sz, 0.95),  // 4: spans along the normals stay (thickness_axis is empty)
  };
  RelationForestOptions o;
  EXPECT_EQ(relation_forest(c, o).significant, (std::vector<int>{0, 1, 2, 3, 4}));
  o.normal_centre_axis = {1, 2};  // handle 2 is not listed
  EXPECT_EQ(relation_forest(c, o).significant, (std::vector<int>{2, 3, 4}));
  o.thickness_axis = {1, 2};  // both rules together
  EXPECT_EQ(relation_forest(c, o).significant, (std::vector<int>{2, 3}));
}

TEST(RelationForest, the_thickness_of_a_slab_is_no_edge) {
  const std::vector<Conditional> c = {
      edge(0, Dof::Sy, 1, Dof::Sx, 0.99),  // 0: handle 0's extent across the slab: left out
      edge(0, Dof::Sx, 1, Dof::Sx, 0.98),  // 1: its span: an edge
      edge(0, Dof::Ty, 1, Dof::Ty, 0.97),  // 2: its centre across the slab: an edge
  };
  RelationForestOptions o;
  o.slab_axis = {1, -1};
  EXPECT_EQ(relation_forest(c, o).significant, (std::vector<int>{1, 2}));

  auto plane = [](Eigen::Vector3d normal, double sx, double sy, double sz) {
    return plane_handle(normal, {{Dof::Sx, sx}, {Dof::Sy, sy}, {Dof::Sz, sz}});
  };
  std::vector<Handle> handles = {
      plane({0.39, 0.04, 0.92}, 0.17, 0.009, 0.03),  // a swept wing's leading edge: thin across y
      plane({1.0, 0.0, 0.0}, 0.001, 0.10, 0.42),     // a car body's side: its thickness along x
      plane({0.0, 1.0, 0.0}, 0.10, 0.0, 0.08),       // a roof, flat: no span along y at all
      plane({0.0, 0.0, 1.0}, 0.10, 0.08, 0.05),      // a box face: nothing thin
  };
  handles.push_back(handles[0]);
  handles.back().family = SurfaceFamily::Cylinder;  // not a plane
  LearnOptions learn;
  EXPECT_EQ(relation_forest_options(learn, handles).slab_axis, (std::vector<int>{1, 0, -1, -1, -1}));
  learn.slab_ratio = 0.6;
  EXPECT_EQ(relation_forest_options(learn, handles).slab_axis, (std::vector<int>{1, 0, -1, 2, -1}));
  learn.slab_ratio = 0.0;
  EXPECT_TRUE(relation_forest_options(learn, handles).slab_axis.empty());
}

TEST(RelationForest, spans_of_a_face_turned_within_its_plane_are_no_edges) {
  const std::vector<Conditional> c = {
      edge(0, Dof::Sx, 1, Dof::Sx, 0.99),  // 0: handle 0's span along x: left out
      edge(0, Dof::Sz, 1, Dof::Sz, 0.98),  // 1: and along z: left out
      edge(0, Dof::Tx, 1, Dof::Tx, 0.97),  // 2: its centre: an edge
      edge(0, Dof::Sy, 1, Dof::Sy, 0.96),  // 3: along its normal: not this rule's
  };
  RelationForestOptions o;
  o.turned_span_axes = {0b101, 0};
  EXPECT_EQ(relation_forest(c, o).significant, (std::vector<int>{2, 3}));

  auto plane = [](Eigen::Vector3d normal, Dof about, double angle) { return plane_handle(normal, {{about, angle}}); };
  std::vector<Handle> handles = {
      plane({0.09, -1.0, 0.0}, Dof::Ry, -67.0),  // a swept wing's lower face: turned 23° about y
      plane({0.0, 1.0, 0.0}, Dof::Ry, 89.0),     // a car's roof along z: aligned
      plane({0.0, 0.0, 1.0}, Dof::Rz, -178.0),   // aligned (2° off 180°)
      plane({0.0, 0.0, 1.0}, Dof::Rx, 40.0),     // an angle about another axis: not its turn
      plane({0.39, 0.04, 0.92}, Dof::Rz, 45.0),  // normal 23° off z: not in a world plane
  };
  LearnOptions learn;
  EXPECT_EQ(relation_forest_options(learn, handles).turned_span_axes, (std::vector<int>{0b101, 0, 0, 0, 0}));
  learn.rotation_std_deg = 30.0;  // 23° is within the rotation threshold now, and the last normal too
  EXPECT_EQ(relation_forest_options(learn, handles).turned_span_axes, (std::vector<int>{0, 0, 0, 0, 0b011}));
  learn.skip_turned_spans = false;
  EXPECT_TRUE(relation_forest_options(learn, handles).turned_span_axes.empty());
}

TEST(RelationForest, geometric_identities_are_mirror_images_and_one_primitives_in_plane_dofs) {
  RelationForestOptions o;
  o.symmetric_pair = {1, 0, -1, -1};
  o.plane_normal = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                    Eigen::Vector3d::UnitZ()};
  Conditional mirror = edge(0, Dof::Sz, 1, Dof::Sz, 0.5);
  EXPECT_TRUE(geometric_identity(mirror, o));  // whatever the correlation
  mirror.source_dof = Dof::Sy;
  EXPECT_FALSE(geometric_identity(mirror, o));  // not the same DOF
  Conditional box = edge(2, Dof::Tx, 3, Dof::Tx, 0.9);  // +y and +z faces: x lies in both planes
  EXPECT_FALSE(geometric_identity(box, o));             // not known to be one primitive
  box.same_primitive = true;
  EXPECT_TRUE(geometric_identity(box, o));
  box.dependent_dof = box.source_dof = Dof::Ty;  // y is the +y face's normal
  EXPECT_FALSE(geometric_identity(box, o));
  Conditional strong = edge(2, Dof::Sx, 3, Dof::Sz, 0.9999);  // within any tolerance, yet two DOFs
  strong.same_primitive = true;
  EXPECT_FALSE(geometric_identity(strong, o));
}

TEST(RelationForest, opposite_faces_of_one_turned_primitive_share_every_extent) {
  // The end faces of a box turned 27° about y (a swept stabiliser's root and tip), and a third
  // face of it, perpendicular to both.
  const Eigen::Vector3d n(std::cos(0.47), 0.0, std::sin(0.47));
  RelationForestOptions o;
  o.plane_normal = {n, -n, Eigen::Vector3d(-n.z(), 0.0, n.x())};
  Conditional ends = edge(0, Dof::Sz, 1, Dof::Sz, 0.9);
  EXPECT_FALSE(geometric_identity(ends, o));  // not known to be one primitive
  ends.same_primitive = true;
  EXPECT_TRUE(geometric_identity(ends, o));  // z is in neither plane, yet the extents agree
  ends.dependent_dof = ends.source_dof = Dof::Sx;
  EXPECT_TRUE(geometric_identity(ends, o));
  ends.dependent_dof = ends.source_dof = Dof::Tz;  // the centres differ by the box's length
  EXPECT_FALSE(geometric_identity(ends, o));
  Conditional across = edge(0, Dof::Sz, 2, Dof::Sz, 0.9);  // perpendicular faces: different spans
  across.same_primitive = true;
  EXPECT_FALSE(geometric_identity(across, o));
  o.plane_normal[1] = Eigen::Vector3d(-std::cos(0.8), 0.0, -std::sin(0.8));  // 19° from opposite
  EXPECT_FALSE(geometric_identity(ends, o));
}

TEST(RelationForest, thickness_axes_of_a_learn_run_come_from_planar_normals) {
  std::vector<Handle> handles(4);
  handles[0].family = SurfaceFamily::Plane;
  handles[0].normal = Eigen::Vector3d::UnitY();
  handles[1].family = SurfaceFamily::Plane;
  handles[1].normal = Eigen::Vector3d(0.0, std::cos(0.35), std::sin(0.35));  // 20 degrees off y
  handles[2].family = SurfaceFamily::Cylinder;                               // not a plane
  handles[2].normal = Eigen::Vector3d::UnitZ();
  handles[3].family = SurfaceFamily::Plane;
  handles[3].normal = -Eigen::Vector3d::UnitX();
  LearnOptions o;
  EXPECT_TRUE(o.skip_normal_spans);
  EXPECT_EQ(relation_forest_options(o, handles).thickness_axis, (std::vector<int>{1, -1, -1, 0}));
  o.rotation_std_deg = 25.0;  // the turned face now counts as facing y
  EXPECT_EQ(relation_forest_options(o, handles).thickness_axis, (std::vector<int>{1, 1, -1, 0}));
  EXPECT_EQ(relation_forest_options(o, handles).normal_centre_axis, (std::vector<int>{1, 1, -1, 0}));
  o.skip_normal_spans = false;
  EXPECT_TRUE(relation_forest_options(o, handles).thickness_axis.empty());
  EXPECT_EQ(relation_forest_options(o, handles).normal_centre_axis, (std::vector<int>{1, 1, -1, 0}));
  o.skip_normal_centres = false;
  EXPECT_TRUE(relation_forest_options(o, handles).normal_centre_axis.empty());
}

TEST(Conditionals, same_primitive_needs_one_volume_piece_in_every_shared_model) {
  // Two handles whose faces lie on one segment of each model: on one box in every model, or, in
  // the second setting, on two separate boxes of that segment's volume in one model.
  auto box_volume = [](int boxes) {
    Mesh volume;
    volume.V.resize(8 * boxes, 3);
    volume.F.resize(12 * boxes, 3);
    const int quad[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (int b = 0; b < boxes; ++b) {
      for (int v = 0; v < 8; ++v) volume.V.row(8 * b + v) = Eigen::RowVector3d((v & 1) + 3 * b, (v >> 1) & 1, (v >> 2) & 1);
      for (int q = 0; q < 6; ++q) {
        volume.F.row(12 * b + 2 * q) = Eigen::RowVector3i(quad[q][0], quad[q][1], quad[q][2]).array() + 8 * b;
        volume.F.row(12 * b + 2 * q + 1) = Eigen::RowVector3i(quad[q][0], quad[q][2], quad[q][3]).array() + 8 * b;
      }
    }
    return volume;
  };
  const int models = 8;
  auto run = [&](bool split_last) {
    std::vector<Abstraction> abstractions(models);
    std::vector<Handle> handles(2);
    for (int m = 0; m < models; ++m) {
      const bool two = split_last && m == models - 1;
      SegmentAbstraction seg;
      seg.segment = 0;
      seg.volume = box_volume(two ? 2 : 1);
      for (int s = 0; s < 2; ++s) {
        Surface surface;
        surface.faces = {two && s == 1 ? 12 : 2 * s, two && s == 1 ? 13 : 2 * s + 1};
        seg.surfaces.push_back(surface);
      }
      abstractions[static_cast<std::size_t>(m)].segments.push_back(seg);
      for (int h = 0; h < 2; ++h) {
        HandleInstance inst;
        inst.shape = m;
        inst.segment = 0;
        inst.surface = h;
        inst.values[Dof::Tz] = 0.1 * m + (h == 0 ? 0.0 : 0.01 * std::sin(3.0 * m));
        handles[static_cast<std::size_t>(h)].instances.push_back(inst);
      }
    }
    for (Handle& h : handles) compute_handle_dofs(h, LearnOptions{});
    const std::vector<Conditional> c = learn_conditionals(handles, LearnOptions{}, 1, &abstractions);
    EXPECT_FALSE(c.empty());
    for (const Conditional& k : c) EXPECT_TRUE(k.same_segment);
    return c.empty() ? false : c.front().same_primitive;
  };
  EXPECT_TRUE(run(false));
  EXPECT_FALSE(run(true));
  // Without abstractions the flag is never set.
  std::vector<Handle> plain{handle_with(Dof::Tx, {1, 2, 3, 4, 5, 6}), handle_with(Dof::Tx, {1, 2, 3, 4, 5, 6.5})};
  for (const Conditional& k : learn_conditionals(plain, LearnOptions{}, 1)) EXPECT_FALSE(k.same_primitive);
}

TEST(RelationForest, options_of_a_learn_run_follow_the_learn_options) {
  std::vector<Handle> handles(3);
  handles[0].symmetric_pair = 1;
  handles[1].symmetric_pair = 0;
  handles[0].family = SurfaceFamily::Plane;
  handles[0].normal = Eigen::Vector3d::UnitY();
  handles[1].family = SurfaceFamily::Cylinder;
  handles[1].normal = Eigen::Vector3d::UnitX();  // not a plane: no normal for the rule
  handles[2].family = SurfaceFamily::Plane;
  handles[2].normal = Eigen::Vector3d::UnitZ();
  LearnOptions o;
  o.rotation_std_deg = 5.0;
  const RelationForestOptions on = relation_forest_options(o, handles);
  EXPECT_EQ(on.identity_tolerance, o.identity_tolerance);
  EXPECT_EQ(on.within_segment_tolerance, o.identity_tolerance_within_segment);
  EXPECT_EQ(on.symmetric_pair, (std::vector<int>{1, 0, -1}));
  EXPECT_TRUE(on.orientation_within_segment);
  ASSERT_EQ(on.plane_normal.size(), 3u);
  EXPECT_EQ(on.plane_normal[0], Eigen::Vector3d::UnitY());
  EXPECT_EQ(on.plane_normal[1], Eigen::Vector3d::Zero());
  EXPECT_EQ(on.plane_normal[2], Eigen::Vector3d::UnitZ());
  EXPECT_EQ(on.in_plane_deg, 5.0);
  EXPECT_TRUE(on.cross_axis_placements_last);
  EXPECT_TRUE(on.placements_last);
  EXPECT_EQ(on.size_agreement, 0.05);
  o.mirror_identities = o.orientation_identities = o.primitive_identities = false;
  o.cross_axis_placements_last = false;
  o.placements_last = false;
  o.size_identity_agreement = 1.0;
  const RelationForestOptions off = relation_forest_options(o, handles);
  EXPECT_TRUE(off.symmetric_pair.empty());
  EXPECT_FALSE(off.orientation_within_segment);
  EXPECT_TRUE(off.plane_normal.empty());
  EXPECT_FALSE(off.cross_axis_placements_last);
  EXPECT_FALSE(off.placements_last);
  EXPECT_EQ(off.size_agreement, 1.0);
}
