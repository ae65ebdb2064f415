// arap: the deformer a user would pick instead of the volumetric one: as-rigid-as-possible
// (Sorkine & Alexa 2007) directly on the original model's parts, each handle target fixing the
// original vertices nearest to its surface (docs/deformation.md, "## arap").
#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/core/format_number.h"
#include "cohandle/error.h"
#include "cohandle/geometry/arap.h"
#include "cohandle/plugin/manifest.h"
#include "cohandle/stages/deformer.h"
#include "common/handle_vertices.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct ArapDeformerOptions {
  int max_iterations = 30;       ///< ARAP local/global iterations per edit; >= 1
  double tolerance = 1e-6;       ///< stop when the relative energy change is below this; >= 0
  double match_distance = 0.01;  ///< a surface fixes original vertices within this distance of it (bbox diagonal 1)
  bool hold_untargeted = true;   ///< vertices of segments without targets stay (DeformRequest's contract)
  bool warm_start = true;        ///< a drag (continues_previous) with the same fixed vertices starts from the previous result
};

class ArapSession : public cohandle::DeformSession {
 public:
  ArapSession(cohandle::deform::HandleIndex index, const ArapDeformerOptions& options)
      : index_(std::move(index)), options_(options) {}

  cohandle::DeformResult deform(const cohandle::DeformRequest& request, const cohandle::StageContext& context) override {
    cohandle::deform::check_request(index_, request);
    const auto start = Clock::now();
    std::vector<cohandle::deform::VertexConstraint> constraints = cohandle::deform::constrain_vertices(index_, request);
    const cohandle::MatrixX3d& rest = index_.mesh.V;
    const Eigen::Index nv = rest.rows();
    std::vector<int> targeted_segments;
    for (const cohandle::SurfaceTarget& t : request.targets) targeted_segments.push_back(t.segment_index);
    std::sort(targeted_segments.begin(), targeted_segments.end());

    // Fixed vertices, increasing: the constrained ones at their targets, and (hold_untargeted)
    // every other vertex of a segment without targets at rest.
    std::vector<char> constrained(static_cast<std::size_t>(nv), 0);
    for (const auto& c : constraints) constrained[static_cast<std::size_t>(c.vertex)] = 1;
    std::vector<char> held(static_cast<std::size_t>(nv), 0);
    if (options_.hold_untargeted) {
      for (std::size_t s = 0; s < index_.segment_vertices.size(); ++s) {
        if (std::binary_search(targeted_segments.begin(), targeted_segments.end(), static_cast<int>(s))) continue;
        for (int v : index_.segment_vertices[s]) held[static_cast<std::size_t>(v)] = 1;
      }
      // A vertex shared with a targeted segment moves with it unless a target pins it.
      for (const cohandle::SurfaceTarget& t : request.targets) {
        for (int v : index_.segment_vertices[static_cast<std::size_t>(t.segment_index)]) held[static_cast<std::size_t>(v)] = 0;
      }
    }
    std::vector<int> fixed;
    cohandle::MatrixX3d positions(nv, 3);
    std::size_t next_constraint = 0;
    for (Eigen::Index v = 0; v < nv; ++v) {
      if (constrained[static_cast<std::size_t>(v)]) {
        positions.row(static_cast<Eigen::Index>(fixed.size())) = constraints[next_constraint++].position.transpose();
        fixed.push_back(static_cast<int>(v));
      } else if (held[static_cast<std::size_t>(v)]) {
        positions.row(static_cast<Eigen::Index>(fixed.size())) = rest.row(v);
        fixed.push_back(static_cast<int>(v));
      }
    }
    positions.conservativeResize(static_cast<Eigen::Index>(fixed.size()), 3);

    cohandle::DeformResult result;
    result.shape_id = index_.shape_id;
    const bool reuse = solver_ && solver_->fixed() == fixed;
    if (!reuse) {
      cohandle::ArapOptions arap;
      arap.max_iterations = options_.max_iterations;
      arap.tolerance = options_.tolerance;
      arap.threads = context.threads;
      solver_.reset();
      previous_.reset();
      solver_ = std::make_unique<cohandle::ArapSolver>(index_.mesh, fixed, arap);
      ++factorisations_;
      result.precompute_seconds = seconds_since(start);
    }
    const auto solve_start = Clock::now();
    const bool warm = reuse && options_.warm_start && request.continues_previous && previous_.has_value();
    const cohandle::ArapSolver::Result solved = solver_->solve(positions, warm ? &*previous_ : nullptr);
    result.solve_seconds = seconds_since(solve_start);
    ++solves_;
    if (options_.warm_start) previous_ = solved.V;
    result.V = solved.V;
    result.iterations = solved.iterations;
    result.energy = solved.energy;
    result.converged = solved.converged;
    for (const auto& c : constraints) {
      result.handle_residual = std::max(result.handle_residual, (result.V.row(c.vertex).transpose() - c.position).norm());
    }
    result.message = "arap: " + std::to_string(constraints.size()) + " vertices on " +
                     std::to_string(request.targets.size()) + " targets, " + std::to_string(fixed.size()) +
                     " fixed, " + std::to_string(solver_->free_vertex_count()) + " free in " +
                     std::to_string(solver_->constrained_part_count()) + " of " + std::to_string(solver_->part_count()) +
                     " parts; factorisation " + (reuse ? "reused" : "computed") + " (factorisations " +
                     std::to_string(factorisations_) + ", solves " + std::to_string(solves_) + ")";
    for (std::size_t t = 0; t < request.targets.size(); ++t) {
      const cohandle::SurfaceTarget& target = request.targets[t];
      if (index_.surface_vertices[static_cast<std::size_t>(target.segment_index)][static_cast<std::size_t>(target.surface)]
              .empty()) {
        result.message += "; target " + std::to_string(t) + " matched no vertex within match_distance " +
                          cohandle::format_number(index_.match_distance);
      }
    }
    return result;
  }

 private:
  cohandle::deform::HandleIndex index_;
  ArapDeformerOptions options_;
  std::unique_ptr<cohandle::ArapSolver> solver_;  // for the last set of fixed vertices
  std::optional<cohandle::MatrixX3d> previous_;   // its last result, the warm start of a drag
  long long factorisations_ = 0;
  long long solves_ = 0;
};

class ArapDeformer : public cohandle::Deformer {
 public:
  explicit ArapDeformer(const nlohmann::json& params) {
    options_.max_iterations = params.value("max_iterations", options_.max_iterations);
    options_.tolerance = params.value("tolerance", options_.tolerance);
    options_.match_distance = params.value("match_distance", options_.match_distance);
    options_.hold_untargeted = params.value("hold_untargeted", options_.hold_untargeted);
    options_.warm_start = params.value("warm_start", options_.warm_start);
    cohandle::ArapOptions check;
    check.max_iterations = options_.max_iterations;
    check.tolerance = options_.tolerance;
    std::string why;
    if (!check.is_valid(&why)) throw cohandle::InputError("arap: " + why);
    if (!(options_.match_distance >= 0.0)) throw cohandle::InputError("arap: match_distance must be >= 0");
  }

  std::unique_ptr<cohandle::DeformSession> prepare(const cohandle::Shape& shape,
                                                   const cohandle::ShapeSegmentation& segmentation,
                                                   const std::vector<std::string>& segment_names,
                                                   const cohandle::Abstraction& abstraction,
                                                   const cohandle::StageContext& context) override {
    return std::make_unique<ArapSession>(cohandle::deform::index_handles(shape, segmentation, segment_names, abstraction,
                                                                         options_.match_distance, context.threads),
                                         options_);
  }

 private:
  ArapDeformerOptions options_;
};

}  // namespace

COHANDLE_PLUGIN("arap", "1.0.0", "As-rigid-as-possible deformation of the original mesh") {
  const ArapDeformerOptions d;
  cohandle::ParamSchema schema;
  schema.add_int("max_iterations", d.max_iterations, "ARAP local/global iterations per edit", 1);
  schema.add_double("tolerance", d.tolerance, "stop when the relative energy change falls below this", 0.0);
  schema.add_double("match_distance", d.match_distance,
                    "a handle surface fixes the original vertices of its segment within this distance of it", 0.0, {},
                    "fraction of the bbox diagonal");
  schema.add_bool("hold_untargeted", d.hold_untargeted, "vertices of segments without targets stay where they are");
  schema.add_bool("warm_start", d.warm_start,
                  "a drag (an edit that continues the previous one and fixes the same vertices) starts from its result");
  registrar.add<ArapDeformer>("arap",
                              "ARAP (Sorkine & Alexa 2007) on the original mesh's parts, handle targets fixing "
                              "the nearest original vertices; one factorisation per set of fixed vertices",
                              schema);
}
