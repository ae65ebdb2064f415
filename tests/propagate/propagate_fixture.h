#pragma once
// A hand-built handle model for the propagate tests, and a small exact-enough L1 solver.
//
// Five models car-0..car-4. Handles (segment on every model in brackets):
//   0 body:+x  plane     tx fixed (std 0.001 < 0.05), sx free            [0]
//   1 body:+z  plane     tz free, sz free                                 [0]
//   2 body:-x  plane     sx free                                          [0]
//   3 wheel-front-left:radial   cylinder  r free, tx fixed                [1]
//   4 wheel-front-right:radial  cylinder  r free (symmetric pair of 3)    [2]
//   5 wheel-front-left:+y       plane     sy free                         [1]
//   6 wheel-rear-left:radial    cylinder  r ranged (absent from car-4)    [3]
// Same-segment contacts: 0-1, 1-2, 3-5; a cross-segment contact 1-3 (not an adjacency).
// Anchors: 0 -> 2, 1 -> 2, 2 -> 0, 3 <-> 4, 5 -> 1, 6 -> 1.
// Conditionals: r4 | r3 (slope 1, residual 0.001), r6 | sz1 (slope 0.5), sz1 | r3 (slope 2),
// sx2 | sx0 (slope 1).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "cohandle/model/handle_model.h"
#include "cohandle/stages/propagator.h"

namespace propagate_test {

using cohandle::Dof;
using cohandle::DofState;

inline cohandle::DofStatistics stat(Dof dof, DofState state, double mean, double std, double threshold) {
  cohandle::DofStatistics d;
  d.dof = dof;
  d.state = state;
  d.mean = mean;
  d.std = std;
  d.min = mean - 2 * std;
  d.max = mean + 2 * std;
  d.range_min = mean - 3 * std;
  d.range_max = mean + 3 * std;
  d.threshold = threshold;
  d.count = 5;
  return d;
}

// Value of handle h's DOF on model s.
inline double value(int h, Dof dof, int s) {
  const double r3 = 0.10 + 0.01 * s;
  switch (h) {
    case 0: return dof == Dof::Tx ? 0.45 + 0.0005 * (s % 2) : 0.30 + 0.02 * s;
    case 1: return dof == Dof::Tz ? 0.10 + 0.03 * s : 2.0 * r3 + 0.2;
    case 2: return 0.30 + 0.02 * s;
    case 3: return dof == Dof::R ? r3 : 0.25;
    case 4: return r3;
    case 5: return 0.05 + 0.01 * s;
    case 6: return 0.5 * (2.0 * r3 + 0.2) + 0.01;
  }
  return 0;
}

inline cohandle::HandleModel make_model() {
  using cohandle::Handle;
  using cohandle::SurfaceFamily;
  cohandle::HandleModel m;
  m.category = "cars";
  struct Spec {
    const char* name;
    SurfaceFamily family;
    int segment;
    std::vector<cohandle::DofStatistics> dofs;
  };
  std::vector<Spec> specs = {
      {"body:+x", SurfaceFamily::Plane, 0, {stat(Dof::Tx, DofState::Fixed, 0.45, 0.001, 0.05), stat(Dof::Sx, DofState::Free, 0.34, 0.03, 0.01)}},
      {"body:+z", SurfaceFamily::Plane, 0, {stat(Dof::Tz, DofState::Free, 0.16, 0.05, 0.05), stat(Dof::Sz, DofState::Free, 0.44, 0.03, 0.01)}},
      {"body:-x", SurfaceFamily::Plane, 0, {stat(Dof::Sx, DofState::Free, 0.34, 0.03, 0.01)}},
      {"wheel-front-left:radial", SurfaceFamily::Cylinder, 1, {stat(Dof::Tx, DofState::Fixed, 0.25, 0.0, 0.05), stat(Dof::R, DofState::Free, 0.12, 0.016, 0.005)}},
      {"wheel-front-right:radial", SurfaceFamily::Cylinder, 2, {stat(Dof::R, DofState::Free, 0.12, 0.016, 0.005)}},
      {"wheel-front-left:+y", SurfaceFamily::Plane, 1, {stat(Dof::Sy, DofState::Free, 0.07, 0.016, 0.005)}},
      {"wheel-rear-left:radial", SurfaceFamily::Cylinder, 3, {stat(Dof::R, DofState::Ranged, 0.23, 0.016, 0.005)}},
  };
  for (std::size_t h = 0; h < specs.size(); ++h) {
    Handle handle;
    handle.cluster = static_cast<int>(h);
    handle.name = specs[h].name;
    handle.family = specs[h].family;
    handle.dofs = specs[h].dofs;
    for (int s = 0; s < 5; ++s) {
      if (h == 6 && s == 4) continue;
      cohandle::HandleInstance inst;
      inst.shape = s;
      inst.shape_id = "car-" + std::to_string(s);
      inst.segment = specs[h].segment;
      inst.surface = 0;
      for (const auto& d : handle.dofs) inst.values[d.dof] = value(static_cast<int>(h), d.dof, s);
      handle.instances.push_back(inst);
    }
    m.handles.push_back(handle);
  }
  m.handles[3].symmetric_pair = 4;
  m.handles[4].symmetric_pair = 3;
  auto conditional = [](int dep, Dof ddof, int src, Dof sdof, double md, double ms, double slope, double residual) {
    cohandle::Conditional c;
    c.dependent_handle = dep;
    c.dependent_dof = ddof;
    c.source_handle = src;
    c.source_dof = sdof;
    c.mean_dependent = md;
    c.mean_source = ms;
    c.slope = slope;
    c.residual_std = residual;
    c.correlation = 0.99;
    c.count = 5;
    return c;
  };
  m.conditionals = {conditional(4, Dof::R, 3, Dof::R, 0.12, 0.12, 1.0, 0.001),
                    conditional(6, Dof::R, 1, Dof::Sz, 0.23, 0.44, 0.5, 0.002),
                    conditional(1, Dof::Sz, 3, Dof::R, 0.44, 0.12, 2.0, 0.004),
                    conditional(2, Dof::Sx, 0, Dof::Sx, 0.34, 0.34, 1.0, 0.002)};
  m.contacts = {{0, 1, 5, true}, {1, 2, 5, true}, {3, 5, 5, true}, {1, 3, 5, false}};
  m.anchors = {2, 2, 0, 4, 3, 1, 1};
  return m;
}

inline std::vector<std::string> shape_ids() { return {"car-0", "car-1", "car-2", "car-3", "car-4"}; }

// Coordinate descent where each step puts one free variable at the weighted median of its
// terms' breakpoints (the exact minimiser along that coordinate), clamped to its bounds. Exact
// for problems whose free variables do not share terms, which is what the tests build.
inline cohandle::PropagationSolution coordinate_l1(const cohandle::PropagationProblem& p) {
  cohandle::PropagationSolution s;
  s.values = cohandle::propagation_start(p);
  s.objective_before = cohandle::propagation_objective(p, s.values);
  for (int iteration = 0; iteration < 100; ++iteration) {
    bool moved = false;
    for (std::size_t i = 0; i < p.variables.size(); ++i) {
      const auto& v = p.variables[i];
      if (v.fixed) continue;
      std::vector<std::pair<double, double>> points;  // (breakpoint, weight)
      for (const auto& t : p.terms) {
        double ci = 0, rest = -t.target;
        for (const auto& [k, c] : t.coefficients) {
          if (static_cast<std::size_t>(k) == i) {
            ci += c;
          } else {
            rest += c * s.values[static_cast<std::size_t>(k)];
          }
        }
        if (ci != 0) points.emplace_back(-rest / ci, t.weight * std::abs(ci));
      }
      if (points.empty()) continue;
      std::sort(points.begin(), points.end());
      double total = 0;
      for (const auto& pt : points) total += pt.second;
      double acc = 0, median = points.back().first;
      for (const auto& pt : points) {
        acc += pt.second;
        if (acc >= total / 2) {
          median = pt.first;
          break;
        }
      }
      median = std::clamp(median, v.lower, v.upper);
      if (std::abs(median - s.values[i]) > 1e-15) moved = true;
      s.values[i] = median;
    }
    ++s.iterations;
    if (!moved) break;
  }
  s.status = "converged";
  s.objective_after = cohandle::propagation_objective(p, s.values);
  s.message = "coordinate weighted medians";
  return s;
}

}  // namespace propagate_test
