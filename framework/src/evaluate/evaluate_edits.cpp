// Edits scored against the generator's rebuilds (docs/applications.md).
#include "cohandle/evaluate/evaluate_edits.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/generate/generator.h"
#include "cohandle/geometry/sample_surface.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/propagate/dof_value.h"
#include "../segment/closest_triangle_grid.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

// Mean over the samples of `from` of the distance to the surface of `to` (its nearest triangle).
double directed_mean_distance(const MatrixX3d& from, const Mesh& to, double max_distance) {
  std::vector<int> faces(static_cast<std::size_t>(to.F.rows()));
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = static_cast<int>(f);
  const segment_internal::ClosestTriangleGrid grid(to.V, to.F, faces);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < from.rows(); ++i) sum += grid.closest(from.row(i).transpose(), max_distance).distance;
  return sum / static_cast<double>(from.rows());
}

MatrixX3d surface_points(const Mesh& m, int samples, std::uint64_t seed) {
  std::vector<int> faces(static_cast<std::size_t>(m.F.rows()));
  for (std::size_t f = 0; f < faces.size(); ++f) faces[f] = static_cast<int>(f);
  return sample_surface(m.V, m.F, faces, samples, seed).points;
}

}  // namespace

std::vector<EvaluationEdit> evaluation_edits(const std::string& family) {
  if (family == "cars") return {{"wheel_radius", "wheel-front-left:radial", Dof::R, 0.2}};
  if (family == "scooters") return {{"front_wheel_radius", "wheel-front:radial", Dof::R, 0.2}};
  throw InputError("no evaluation edits are defined for the family '" + family +
                   "'; cohandle evaluate scores generated collections of: cars, scooters");
}

EvaluationStyle evaluation_style(const std::string& family) {
  // Wheels a little over two of the family's standard deviations bigger, spread less: a
  // collection whose wheels sit at the top of the evaluated one's range.
  if (family == "cars") return {"big-wheels", {{"wheel_radius", changed_distribution(family, "wheel_radius", 0.40, 0.015)}}};
  if (family == "scooters") {
    return {"big-wheels", {{"front_wheel_radius", changed_distribution(family, "front_wheel_radius", 0.25, 0.012)}}};
  }
  throw InputError("no evaluation style is defined for the family '" + family +
                   "'; cohandle evaluate scores generated collections of: cars, scooters");
}

namespace {

Mesh unit_box(const Mesh& m) {
  Mesh out = m;
  const Eigen::RowVector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
  const double diagonal = (hi - lo).norm();
  if (!(diagonal > 0)) throw InputError("Chamfer distance: a mesh has an empty bounding box");
  out.V = (m.V.rowwise() - 0.5 * (lo + hi)) / diagonal;
  return out;
}

}  // namespace

double shape_chamfer(const Mesh& a, const Mesh& b, int samples, std::uint64_t seed) {
  if (a.F.rows() == 0 || b.F.rows() == 0) throw InputError("Chamfer distance: a mesh has no faces");
  return symmetric_chamfer(unit_box(a), unit_box(b), samples, seed);
}

double symmetric_chamfer(const Mesh& a, const Mesh& b, int samples, std::uint64_t seed) {
  if (a.F.rows() == 0 || b.F.rows() == 0) throw InputError("Chamfer distance: a mesh has no faces");
  if (samples < 1) throw InputError("Chamfer distance: at least one sample per mesh");
  const MatrixX3d pa = surface_points(a, samples, seed), pb = surface_points(b, samples, seed + 1);
  const double diagonal = (b.V.colwise().maxCoeff() - b.V.colwise().minCoeff()).norm();
  if (!(diagonal > 0)) throw InputError("Chamfer distance: the reference mesh has an empty bounding box");
  // Farther than both boxes together is not a distance two models of one scene have.
  const double reach = 2.0 * ((a.V.colwise().maxCoeff().cwiseMax(b.V.colwise().maxCoeff())) -
                              (a.V.colwise().minCoeff().cwiseMin(b.V.colwise().minCoeff())))
                                 .norm();
  return 0.5 * (directed_mean_distance(pa, b, reach) + directed_mean_distance(pb, a, reach)) / diagonal;
}

nlohmann::json to_json(const Evaluation& e) {
  nlohmann::json edits = nlohmann::json::array();
  for (const EditScore& s : e.edits) {
    edits.push_back({{"shape", s.shape},
                     {"parameter", s.parameter},
                     {"handle", s.handle},
                     {"dof", s.dof},
                     {"change", s.change},
                     {"task", s.task},
                     {"baseline_task", s.baseline_task},
                     {"chamfer_to_truth", s.chamfer_to_truth},
                     {"chamfer_no_propagation", s.chamfer_no_propagation},
                     {"chamfer_unedited", s.chamfer_unedited}});
  }
  nlohmann::json co = nlohmann::json::array();
  for (const EditScore& s : e.co_deform) {
    co.push_back({{"shape", s.shape}, {"task", s.task}, {"chamfer_to_truth", s.chamfer_to_truth},
                  {"chamfer_unedited", s.chamfer_unedited}});
  }
  const auto styled = [](const std::vector<EditScore>& scores) {
    nlohmann::json out = nlohmann::json::array();
    for (const EditScore& s : scores) {
      out.push_back({{"shape", s.shape}, {"task", s.task}, {"chamfer_to_truth", s.chamfer_to_truth},
                     {"chamfer_unedited", s.chamfer_unedited}});
    }
    return out;
  };
  return {{"family", e.family},
          {"deformer", e.deformer},
          {"edits", edits},
          {"co_deform", co},
          {"style", e.style},
          {"style_target_run", e.style_target_run},
          {"style_transfer", styled(e.style_transfer)},
          {"style_transfer_likelihood", styled(e.style_transfer_likelihood)},
          {"metrics",
           {{"edit.count." + e.family, e.edits.size()},
            {"edit.chamfer_to_truth." + e.family, e.chamfer_to_truth},
            {"edit.chamfer_no_propagation." + e.family, e.chamfer_no_propagation},
            {"edit.chamfer_unedited." + e.family, e.chamfer_unedited},
            {"edit.co_deform.models." + e.family, e.co_deform.size()},
            {"edit.co_deform.chamfer_to_truth." + e.family, e.co_deform_chamfer_to_truth},
            {"edit.style_transfer.models." + e.family, e.style_transfer.size()},
            {"edit.style_transfer.chamfer_to_truth." + e.family, e.style_chamfer_to_truth},
            {"edit.style_transfer.chamfer_unedited." + e.family, e.style_chamfer_unedited},
            {"edit.style_transfer.likelihood.chamfer_to_truth." + e.family, e.style_likelihood_chamfer_to_truth}}}};
}

Evaluation evaluate_pipeline(const Pipeline& pipeline, PluginHost& host, const RunOptions& options, int samples) {
  const std::string& family = pipeline.collection.generate;
  if (family.empty()) {
    throw InputError("cohandle evaluate scores edits against the generator's rebuilds: the collection must be "
                     "generated ('collection: { generate: cars, count: 20 }')",
                     {pipeline.file});
  }
  const std::vector<EvaluationEdit> kinds = evaluation_edits(family);
  for (StageKind needed : {StageKind::Cluster, StageKind::Propagate, StageKind::Deform}) {
    if (pipeline.stage(needed) == nullptr) {
      throw InputError("cohandle evaluate needs the '" + to_string(needed) + "' stage (edits are learned, propagated "
                       "and deformed); add stages." + to_string(needed),
                       {pipeline.file});
    }
  }
  Pipeline p = pipeline;
  p.tasks.clear();
  p.output.format = "obj";
  p.output.segments = false;
  GenerateOptions generate;
  generate.family = family;
  generate.count = pipeline.collection.count;
  generate.seed = pipeline.collection.seed;
  generate.density = pipeline.collection.density;
  generate.threads = 1;
  // The ids the run gives the models (the generator's), without building them twice.
  std::vector<std::string> ids;
  {
    const std::string prefix = family.substr(0, family.size() - 1) + "-";
    const std::size_t width = pipeline.collection.count > 100 ? std::to_string(pipeline.collection.count - 1).size() : 2;
    for (int i = 0; i < pipeline.collection.count; ++i) {
      std::string n = std::to_string(i);
      ids.push_back(prefix + std::string(width > n.size() ? width - n.size() : 0, '0') + n);
    }
  }
  Evaluation result;
  result.family = family;
  result.deformer = pipeline.stage(StageKind::Deform)->plugin;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    for (const EvaluationEdit& kind : kinds) {
      DofTarget target;
      target.dof = kind.dof;
      target.value = kind.change;
      target.relative = true;
      EditScore score;
      score.shape = ids[i];
      score.parameter = kind.parameter;
      score.handle = kind.handle;
      score.dof = to_string(kind.dof);
      score.change = kind.change;
      for (bool propagate : {true, false}) {
        TaskSpec t;
        t.task.kind = TaskKind::Edit;
        t.task.index = static_cast<int>(p.tasks.size());
        t.task.shape_id = ids[i];
        t.task.propagate = propagate;
        Edit e;
        e.shape_id = ids[i];
        e.handle = kind.handle;
        e.targets = {target};
        t.task.edits = {e};
        t.source = {{"edit",
                     {{"shape", ids[i]},
                      {"handle", kind.handle},
                      {"set", {{to_string(kind.dof), format_dof_target(target)}}},
                      {"propagate", propagate}}}};
        t.where = {pipeline.file, 0, 0};
        (propagate ? score.task : score.baseline_task) = t.task.index;
        p.tasks.push_back(t);
      }
      result.edits.push_back(score);
    }
  }
  // The co-deformation: the first edit kind on the first model, carried to every model.
  const int co_task = static_cast<int>(p.tasks.size());
  {
    TaskSpec t;
    t.task.kind = TaskKind::CoDeform;
    t.task.index = co_task;
    t.task.shape_id = ids.front();
    DofTarget target;
    target.dof = kinds.front().dof;
    target.value = kinds.front().change;
    target.relative = true;
    Edit e;
    e.shape_id = ids.front();
    e.handle = kinds.front().handle;
    e.targets = {target};
    t.task.edits = {e};
    t.source = {{"co-deform",
                 {{"shape", ids.front()},
                  {"handle", kinds.front().handle},
                  {"set", {{to_string(target.dof), format_dof_target(target)}}}}}};
    t.where = {pipeline.file, 0, 0};
    p.tasks.push_back(t);
  }
  RunOptions run_options = options;
  if (run_options.out_dir.empty()) run_options.out_dir = pipeline.output.dir + "-evaluate";
  // The style transfers' target: the same collection (same seed, so the same random draws) with
  // the evaluation style's distributions, learned with the same stages before the run that uses
  // it. Its model i is model i as the style's generator makes it: the truth of model i's transfer.
  const EvaluationStyle style = evaluation_style(family);
  for (const auto& [name, d] : pipeline.collection.parameters) {
    if (style.distributions.count(name) != 0) {
      throw InputError("cohandle evaluate: the collection sets the distribution of '" + name +
                           "', which the evaluation style '" + style.name + "' changes; leave it at the family's own",
                       {pipeline.file});
    }
  }
  result.style = style.name;
  {
    Pipeline target = pipeline;
    target.tasks.clear();
    for (const auto& [name, d] : style.distributions) target.collection.parameters[name] = d;
    target.output.segments = false;
    RunOptions target_options = run_options;
    target_options.out_dir = run_options.out_dir + "-style-target";
    target_options.analysis = nullptr;
    result.style_target_run = fs::absolute(run_pipeline(target, host, target_options).out_dir).lexically_normal().string();
  }
  // Per model two transfers, "standing" (the default) and "likelihood" (YK14 Eq. 6 as written).
  const int first_style_task = static_cast<int>(p.tasks.size());
  for (const char* transfer : {"standing", "likelihood"}) {
    for (const std::string& id : ids) {
      TaskSpec t;
      t.task.kind = TaskKind::StyleTransfer;
      t.task.index = static_cast<int>(p.tasks.size());
      t.task.shape_id = id;
      t.style_target_run = result.style_target_run;
      t.style_transfer = transfer;
      t.source = {{"style-transfer", {{"shape", id}, {"target", {{"run", result.style_target_run}}}, {"transfer", transfer}}}};
      t.where = {pipeline.file, 0, 0};
      p.tasks.push_back(t);
    }
  }
  const RunSummary summary = run_pipeline(p, host, run_options);
  result.out_dir = summary.out_dir;

  parallel_for(result.edits.size(), options.threads <= 0 ? 0 : options.threads, [&](std::size_t k) {
    EditScore& s = result.edits[k];
    const std::size_t index = static_cast<std::size_t>(std::find(ids.begin(), ids.end(), s.shape) - ids.begin());
    const std::map<std::string, double> original = sample_parameters(family, generate.seed, index, pipeline.collection.parameters);
    const std::map<std::string, double> rebuilt =
        rebuild_parameters(family, original, {{s.parameter, original.at(s.parameter) * (1.0 + s.change)}});
    const Mesh truth = build_model(family, rebuilt, generate.density, nullptr);
    const fs::path edits = fs::path(summary.out_dir) / "edits";
    const std::uint64_t seed = pipeline.seed * 1000003ull + k;
    const fs::path propagated = edits / (std::to_string(s.task) + "-" + s.shape);
    const fs::path baseline = edits / (std::to_string(s.baseline_task) + "-" + s.shape);
    write_obj((propagated / "truth.obj").string(), truth);  // the rebuild the edit is scored against
    s.chamfer_to_truth = symmetric_chamfer(read_mesh((propagated / "deformed.obj").string()), truth, samples, seed);
    s.chamfer_no_propagation = symmetric_chamfer(read_mesh((baseline / "deformed.obj").string()), truth, samples, seed);
    s.chamfer_unedited = symmetric_chamfer(read_mesh((propagated / "original.obj").string()), truth, samples, seed);
  });
  // The co-deformed models: those with a folder (co_deform.json lists the skipped ones).
  for (const std::string& id : ids) {
    const fs::path folder = fs::path(summary.out_dir) / "edits" / (std::to_string(co_task) + "-" + id);
    if (!fs::exists(folder / "deformed.obj")) continue;
    EditScore score;
    score.shape = id;
    score.parameter = kinds.front().parameter;
    score.handle = kinds.front().handle;
    score.dof = to_string(kinds.front().dof);
    score.change = kinds.front().change;
    score.task = co_task;
    result.co_deform.push_back(score);
  }
  parallel_for(result.co_deform.size(), options.threads <= 0 ? 0 : options.threads, [&](std::size_t k) {
    EditScore& s = result.co_deform[k];
    const std::size_t index = static_cast<std::size_t>(std::find(ids.begin(), ids.end(), s.shape) - ids.begin());
    const std::map<std::string, double> original = sample_parameters(family, generate.seed, index, pipeline.collection.parameters);
    const Mesh truth = build_model(
        family, rebuild_parameters(family, original, {{s.parameter, original.at(s.parameter) * (1.0 + s.change)}}),
        generate.density, nullptr);
    const fs::path folder = fs::path(summary.out_dir) / "edits" / (std::to_string(co_task) + "-" + s.shape);
    const std::uint64_t seed = pipeline.seed * 1000003ull + 500009ull + k;
    s.chamfer_to_truth = symmetric_chamfer(read_mesh((folder / "deformed.obj").string()), truth, samples, seed);
    s.chamfer_unedited = symmetric_chamfer(read_mesh((folder / "original.obj").string()), truth, samples, seed);
  });
  // The style transfers: those with a folder (a model whose handles match none of the target's
  // is skipped and reported by the run).
  std::map<std::string, ParameterDistribution> style_distributions = pipeline.collection.parameters;
  for (const auto& [name, d] : style.distributions) style_distributions[name] = d;
  const auto score_style = [&](int first_task, std::vector<EditScore>* scores, double* to_truth, double* unedited) {
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const int task = first_task + static_cast<int>(i);
      if (!fs::exists(fs::path(summary.out_dir) / "edits" / (std::to_string(task) + "-" + ids[i]) / "deformed.obj")) continue;
      EditScore score;
      score.shape = ids[i];
      score.task = task;
      scores->push_back(score);
    }
    parallel_for(scores->size(), options.threads <= 0 ? 0 : options.threads, [&](std::size_t k) {
      EditScore& s = (*scores)[k];
      const std::size_t index = static_cast<std::size_t>(std::find(ids.begin(), ids.end(), s.shape) - ids.begin());
      const Mesh truth =
          build_model(family, sample_parameters(family, generate.seed, index, style_distributions), generate.density, nullptr);
      const fs::path folder = fs::path(summary.out_dir) / "edits" / (std::to_string(s.task) + "-" + s.shape);
      write_obj((folder / "truth.obj").string(), truth);
      const std::uint64_t seed = pipeline.seed * 1000003ull + 700001ull + k;
      s.chamfer_to_truth = shape_chamfer(read_mesh((folder / "deformed.obj").string()), truth, samples, seed);
      s.chamfer_unedited = shape_chamfer(read_mesh((folder / "original.obj").string()), truth, samples, seed);
    });
    for (const EditScore& s : *scores) {
      *to_truth += s.chamfer_to_truth;
      *unedited += s.chamfer_unedited;
    }
    *to_truth /= std::max<double>(1.0, static_cast<double>(scores->size()));
    *unedited /= std::max<double>(1.0, static_cast<double>(scores->size()));
  };
  score_style(first_style_task, &result.style_transfer, &result.style_chamfer_to_truth, &result.style_chamfer_unedited);
  double likelihood_unedited = 0.0;
  score_style(first_style_task + static_cast<int>(ids.size()), &result.style_transfer_likelihood,
              &result.style_likelihood_chamfer_to_truth, &likelihood_unedited);
  for (const EditScore& s : result.co_deform) result.co_deform_chamfer_to_truth += s.chamfer_to_truth;
  result.co_deform_chamfer_to_truth /= std::max<double>(1.0, static_cast<double>(result.co_deform.size()));
  for (const EditScore& s : result.edits) {
    result.chamfer_to_truth += s.chamfer_to_truth;
    result.chamfer_no_propagation += s.chamfer_no_propagation;
    result.chamfer_unedited += s.chamfer_unedited;
  }
  const double n = std::max<double>(1.0, static_cast<double>(result.edits.size()));
  result.chamfer_to_truth /= n;
  result.chamfer_no_propagation /= n;
  result.chamfer_unedited /= n;
  std::ofstream out(fs::path(summary.out_dir) / "evaluate.json", std::ios::binary);
  out << to_json(result).dump(1) << "\n";
  if (!out) throw InputError("cannot write evaluate.json", {summary.out_dir});
  return result;
}

}  // namespace cohandle
