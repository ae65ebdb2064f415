#pragma once
// evaluate_edits: edits scored against the generator's ground truth (`cohandle evaluate`,
// docs/applications.md "Accuracy against ground truth").
//
// For a generated collection, each evaluation edit changes one family parameter that other
// parameters are coupled to (a car's wheel radius: its housings follow). On every model the
// edit is made on the handle DOF that measures the parameter, propagated and deformed; the
// generator rebuilds the same model with the parameter changed and its coupled parameters at
// their conditional mean (rebuild_parameters, docs/generator.md). The score is the symmetric
// Chamfer distance between the deformed model and that rebuild over the rebuild's bounding-box
// diagonal; the baseline is the same edit with no propagation (only the edited handle moves).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/generate/generator.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/model/mesh.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/pipeline/run_pipeline.h"

namespace cohandle {

class PluginHost;

/// One kind of evaluation edit: family parameter `parameter` scaled by (1 + change), made as
/// the relative edit `change` of DOF `dof` of handle `handle` (a handle name the analysis
/// learns on the family).
struct EvaluationEdit {
  std::string parameter;
  std::string handle;
  Dof dof = Dof::R;
  double change = 0.2;  ///< relative: 0.2 is +20 %
};

/// The evaluation edits of `family` (cars: the wheel radius; scooters: the front wheel radius).
/// Throws InputError naming the families that have them for any other family.
COHANDLE_EXPORT std::vector<EvaluationEdit> evaluation_edits(const std::string& family);

/// The evaluation style of a family: a target collection of the same family whose
/// independent parameters `distributions` are changed (cars and scooters: bigger wheels), made
/// with the same seed, so that its model i comes from the same random draws as model i of the
/// evaluated collection: the same car with its wheels (and the housings coupled to them) where
/// the style's distribution puts them. Each model of the evaluated collection is
/// style-transferred toward it (YK14 Eq. 6) and scored against that model.
struct EvaluationStyle {
  std::string name;  ///< e.g. "big-wheels"
  std::map<std::string, ParameterDistribution> distributions;
};

/// The evaluation style of `family`. Throws InputError as evaluation_edits does.
COHANDLE_EXPORT EvaluationStyle evaluation_style(const std::string& family);

/// symmetric_chamfer of `a` and `b` each moved to its bounding-box centre and scaled to a unit
/// diagonal: a distance between shapes up to position and size. A style transfer carries
/// proportions, not absolute size: each collection's statistics are relative to its own mean
/// model (docs/learning.md, "Statistics frame"). Throws as symmetric_chamfer does.
COHANDLE_EXPORT double shape_chamfer(const Mesh& a, const Mesh& b, int samples, std::uint64_t seed);

/// The symmetric Chamfer distance between the surfaces of `a` and `b`: `samples` points drawn
/// by area on each (seeded by `seed`), the mean over a's points of the distance to b's surface
/// (its nearest triangle) and the other way round, averaged, divided by the bounding-box
/// diagonal of `b`. Point-to-surface distances, so that identical surfaces score 0 whatever
/// their tessellations.
/// Units: fractions of that diagonal. Throws InputError when a mesh has no faces or `samples` < 1.
COHANDLE_EXPORT double symmetric_chamfer(const Mesh& a, const Mesh& b, int samples, std::uint64_t seed);

struct EditScore {
  std::string shape;
  std::string parameter;
  std::string handle;
  std::string dof;
  double change = 0.0;
  int task = -1;           ///< the propagated edit's task (edits/<task>-<shape>/)
  int baseline_task = -1;  ///< the no-propagation edit's task
  double chamfer_to_truth = 0.0;        ///< propagated and deformed vs the rebuild
  double chamfer_no_propagation = 0.0;  ///< the edited handle alone moved vs the rebuild
  double chamfer_unedited = 0.0;        ///< the model before the edit vs the rebuild
};

struct Evaluation {
  std::string family;
  std::string out_dir;  ///< the run's folder (evaluate.json is in it)
  std::string deformer;
  std::vector<EditScore> edits;
  double chamfer_to_truth = 0.0;        ///< mean over edits
  double chamfer_no_propagation = 0.0;  ///< mean over edits
  double chamfer_unedited = 0.0;        ///< mean over edits
  /// The first evaluation edit as one co-deformation from the first model, carried to every
  /// model: per model scored like the edits (the models it skipped are not scored).
  std::vector<EditScore> co_deform;
  double co_deform_chamfer_to_truth = 0.0;  ///< mean over the co-deformed models
  /// Every model style-transferred toward the family's evaluation style (evaluation_style),
  /// learned from `style_target_run` (the same collection, same seed, with the style's
  /// distributions), and scored against that collection's model of the same index;
  /// chamfer_to_truth and chamfer_unedited are shape_chamfer figures (the models a transfer
  /// skipped are not scored). `style_transfer` with `transfer: standing` (the default),
  /// `style_transfer_likelihood` with `transfer: likelihood` (YK14 Eq. 6 as written).
  std::string style;
  std::string style_target_run;
  std::vector<EditScore> style_transfer;
  double style_chamfer_to_truth = 0.0;  ///< mean over the style-transferred models
  double style_chamfer_unedited = 0.0;  ///< the same models before the transfer
  std::vector<EditScore> style_transfer_likelihood;
  double style_likelihood_chamfer_to_truth = 0.0;  ///< mean over those models
};

COHANDLE_EXPORT nlohmann::json to_json(const Evaluation& evaluation);

/// Runs `pipeline` (a generated collection with cluster, propagate and deform stages; its own
/// tasks are replaced) with two tasks per model and evaluation edit, the propagated edit and
/// its no-propagation baseline, one co-deformation of the first edit from the first model, and
/// one style transfer per model toward the family's evaluation style (whose collection is
/// learned first with the same stages into the output folder + "-style-target"), into
/// `options.out_dir` (default: output.dir + "-evaluate"),
/// scores them (`samples` surface points per mesh) and writes evaluate.json into the run's
/// folder. Throws InputError for a collection that is not generated, a family without
/// evaluation edits, missing stages, and whatever run_pipeline throws.
COHANDLE_EXPORT Evaluation evaluate_pipeline(const Pipeline& pipeline, PluginHost& host, const RunOptions& options,
                                             int samples = 2000);

}  // namespace cohandle
