#include "cohandle/editor/editor_session.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "cohandle/deform/deform_request.h"
#include "cohandle/error.h"
#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/handle_motions.h"
#include "cohandle/propagate/plan_task.h"
#include "cohandle/propagate/resolve_edits.h"
#include "cohandle/report/mesh_payload.h"

namespace cohandle {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A handle name as an fnmatch pattern that matches only itself (edits address handles by name,
// and a name may hold '[' or '*').
std::string literal_pattern(const std::string& name) {
  std::string out;
  for (char c : name) {
    if (c == '*' || c == '?' || c == '[' || c == ']' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

bool is_ratio_dof(Dof d) { return d == Dof::Sx || d == Dof::Sy || d == Dof::Sz || d == Dof::R || d == Dof::L; }

// plan_task's messages start with "tasks[0] (edit on 'car-01')": the editor has no tasks.
std::string editor_message(const std::string& message) {
  if (message.rfind("tasks[", 0) != 0) return message;
  const std::size_t colon = message.find(": ");
  return colon == std::string::npos ? message : "edit" + message.substr(colon);
}

// The faces `faces` of `volume` as a mesh of their own (the vertices they use only).
Mesh sub_mesh(const Mesh& volume, const std::vector<int>& faces) {
  std::map<int, int> remap;
  Mesh out;
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t k = 0; k < faces.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      const int v = volume.F(faces[k], c);
      out.F(static_cast<Eigen::Index>(k), c) = remap.emplace(v, static_cast<int>(remap.size())).first->second;
    }
  }
  out.V.resize(static_cast<Eigen::Index>(remap.size()), 3);
  for (const auto& [old_index, new_index] : remap) out.V.row(new_index) = volume.V.row(old_index);
  return out;
}

// Area-weighted centroid of a mesh's faces (the DOF t of a surface, docs/learning.md); the
// vertex mean when every face is degenerate.
Eigen::Vector3d area_centroid(const Mesh& mesh) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const double w = 0.5 * (b - a).cross(c - a).norm();
    sum += w * (a + b + c) / 3.0;
    area += w;
  }
  if (area > 0) return sum / area;
  return mesh.V.rows() > 0 ? Eigen::Vector3d(mesh.V.colwise().mean()) : Eigen::Vector3d::Zero();
}

nlohmann::json payload_of(const Mesh& mesh) {
  return mesh_payload(mesh, cluster_vertices(mesh, static_cast<std::size_t>(mesh.F.rows()) + 1));
}

nlohmann::json vector_json(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

}  // namespace

EditorSession::EditorSession(std::shared_ptr<const EditorModel> model)
    : model_(std::move(model)), options_(model_->propagation) {
  propagator_ = model_->make_propagator();
  deformer_ = model_->make_deformer();
}

EditorSession::~EditorSession() = default;

void EditorSession::require_open() const {
  if (shape_ < 0) throw InputError("no model is open; open one first (POST /api/open with its index)");
}

DeformSession& EditorSession::deformer_of(int shape) {
  auto& session = sessions_[shape];
  if (!session) {
    const auto index = static_cast<std::size_t>(shape);
    const AnalysisResult& a = model_->analysis;
    StageContext context;
    context.threads = 1;  // a client's work stays on its request's thread
    context.seed = model_->seed;
    session = deformer_->prepare(a.collection.shapes[index], a.segmentation.shapes[index], a.segmentation.segment_names,
                                 a.co_constrained[index], context);
    if (!session) throw PluginError(model_->deform_plugin, model_->deform_plugin, "prepare returned no session");
  }
  return *session;
}

void EditorSession::open(int shape) {
  const int count = static_cast<int>(model_->shape_ids.size());
  if (shape < 0 || shape >= count) {
    throw InputError("model index " + std::to_string(shape) + " is outside the collection [0, " +
                     std::to_string(count) + "); pick one of the collection's models");
  }
  deformer_of(shape);
  shape_ = shape;
  values_.clear();
  undo_.clear();
  redo_.clear();
  current_ = evaluate(shape_, values_, options_, deformer_of(shape_));
}

EditorUpdate EditorSession::evaluate(int shape, const std::vector<EditedHandle>& values,
                                     const PropagationOptions& options, DeformSession& session) const {
  const auto start = Clock::now();
  const AnalysisResult& a = model_->analysis;
  const auto index = static_cast<std::size_t>(shape);
  const Shape& model_shape = a.collection.shapes[index];
  EditorUpdate update;
  update.plan.shape_id = model_shape.id;
  update.plan.constraints = to_string(options.constraints);
  if (values.empty()) {
    // Nothing edited: the model exactly as it is (undo back to the start restores it bit for bit).
    update.V = model_shape.mesh.V;
    update.total_seconds = seconds_since(start);
    return update;
  }
  EditTask task;
  task.kind = TaskKind::Edit;
  task.shape_id = model_shape.id;
  for (const EditedHandle& e : values) {
    Edit edit;
    edit.shape_id = model_shape.id;
    edit.handle = literal_pattern(a.model.handles[static_cast<std::size_t>(e.handle)].name);
    for (const auto& [dof, value] : e.values) edit.targets.push_back({dof, value, false, false});
    task.edits.push_back(std::move(edit));
  }
  StageContext context;
  context.threads = 1;
  context.seed = model_->seed;
  const auto propagate_start = Clock::now();
  try {
    update.plan = plan_task(
        a.model, model_->shape_ids, task, options, model_->seed,
        [&](const PropagationProblem& problem) {
          try {
            return propagator_->solve(problem, context);
          } catch (const InputError&) {
            throw;
          } catch (const PluginError&) {
            throw;
          } catch (const std::exception& e) {
            throw PluginError(model_->propagate_plugin, model_->propagate_plugin, e.what());
          }
        },
        model_->propagate_plugin);
  } catch (const InputError& e) {
    throw InputError(editor_message(e.message()));
  }
  update.propagate_seconds = seconds_since(propagate_start);
  const auto deform_start = Clock::now();
  update.request = deform_request(a.model, shape, a.co_constrained[index], handle_motions(update.plan));
  update.request.continues_previous = true;  // successive edits of a model are a drag
  DeformResult result;
  try {
    result = session.deform(update.request, context);
  } catch (const InputError&) {
    throw;
  } catch (const PluginError&) {
    throw;
  } catch (const std::exception& e) {
    throw PluginError(model_->deform_plugin, model_->deform_plugin, e.what());
  }
  if (result.V.rows() != model_shape.mesh.V.rows() || !result.V.allFinite()) {
    throw PluginError(model_->deform_plugin, model_->deform_plugin,
                      "returned " + std::to_string(result.V.rows()) + " vertices for a mesh of " +
                          std::to_string(model_shape.mesh.V.rows()) + " (or non-finite ones)");
  }
  update.V = std::move(result.V);
  update.deform_seconds = seconds_since(deform_start);
  update.total_seconds = seconds_since(start);
  return update;
}

const EditorUpdate& EditorSession::set_values(int handle, const std::map<Dof, double>& values, bool new_step) {
  require_open();
  const HandleModel& model = model_->analysis.model;
  const int handles = static_cast<int>(model.handles.size());
  if (handle < 0 || handle >= handles) {
    throw InputError("handle index " + std::to_string(handle) + " is outside the model's handles [0, " +
                     std::to_string(handles) + ")");
  }
  const Handle& h = model.handles[static_cast<std::size_t>(handle)];
  const HandleConfiguration configuration = handle_configuration(model, shape_);
  const auto& present = configuration[static_cast<std::size_t>(handle)];
  if (present.empty()) {
    throw InputError("handle '" + h.name + "' is not on model '" + model_->shape_ids[static_cast<std::size_t>(shape_)] + "'");
  }
  if (values.empty()) throw InputError("no DOF values given for handle '" + h.name + "'");
  if (match_handles(model, literal_pattern(h.name), "edit").size() != 1) {
    throw InputError("handle '" + h.name +
                     "' shares its name with another handle, so the editor cannot address it alone; runs of this "
                     "version name every handle uniquely (docs/learning.md): run the analysis again");
  }
  for (const auto& [dof, value] : values) {
    if (present.count(dof) == 0) {
      std::string names;
      for (const auto& entry : present) names += (names.empty() ? "" : ", ") + to_string(entry.first);
      throw InputError("handle '" + h.name + "' has no DOF '" + to_string(dof) + "' on this model; it has " + names);
    }
    if (!std::isfinite(value)) throw InputError("the value of '" + to_string(dof) + "' is not a finite number");
  }
  std::vector<EditedHandle> candidate = values_;
  EditedHandle edited{handle, {}};
  auto it = std::find_if(candidate.begin(), candidate.end(), [&](const EditedHandle& e) { return e.handle == handle; });
  if (it != candidate.end()) {
    edited = *it;
    candidate.erase(it);
  }
  for (const auto& [dof, value] : values) edited.values[dof] = value;
  candidate.push_back(edited);  // the latest edited handle goes last: it wins over an adjacent one
  EditorUpdate update = evaluate(shape_, candidate, options_, deformer_of(shape_));
  // Values the propagation overrode (an adjacent handle set later) are dropped from the state.
  candidate.erase(std::remove_if(candidate.begin(), candidate.end(),
                                 [&](const EditedHandle& e) {
                                   return std::none_of(update.plan.user_values.begin(), update.plan.user_values.end(),
                                                       [&](const ResolvedDofValue& v) { return v.handle == e.handle; });
                                 }),
                  candidate.end());
  if (new_step || undo_.empty()) {
    undo_.push_back(values_);
    redo_.clear();
  }
  values_ = std::move(candidate);
  current_ = std::move(update);
  return current_;
}

bool EditorSession::undo() {
  if (undo_.empty()) return false;
  EditorUpdate update = evaluate(shape_, undo_.back(), options_, deformer_of(shape_));
  redo_.push_back(values_);
  values_ = undo_.back();
  undo_.pop_back();
  current_ = std::move(update);
  return true;
}

bool EditorSession::redo() {
  if (redo_.empty()) return false;
  EditorUpdate update = evaluate(shape_, redo_.back(), options_, deformer_of(shape_));
  undo_.push_back(values_);
  values_ = redo_.back();
  redo_.pop_back();
  current_ = std::move(update);
  return true;
}

void EditorSession::set_constraints(ConstraintsMode mode) {
  require_open();
  PropagationOptions options = options_;
  options.constraints = mode;
  EditorUpdate update = evaluate(shape_, values_, options, deformer_of(shape_));
  options_ = options;
  current_ = std::move(update);
}

std::vector<CoDeformation> EditorSession::co_deform() {
  require_open();
  const HandleModel& model = model_->analysis.model;
  const HandleConfiguration here = handle_configuration(model, shape_);
  std::vector<CoDeformation> out;
  for (int j = 0; j < static_cast<int>(model_->shape_ids.size()); ++j) {
    if (j == shape_) continue;
    CoDeformation co;
    co.shape = j;
    const HandleConfiguration there = handle_configuration(model, j);
    std::vector<EditedHandle> transferred;
    for (const EditedHandle& e : values_) {
      const auto& mine = here[static_cast<std::size_t>(e.handle)];
      const auto& theirs = there[static_cast<std::size_t>(e.handle)];
      const std::string& name = model.handles[static_cast<std::size_t>(e.handle)].name;
      if (theirs.empty()) {
        co.notes.push_back("handle '" + name + "' is not on this model");
        continue;
      }
      EditedHandle t{e.handle, {}};
      for (const auto& [dof, value] : e.values) {
        auto before = mine.find(dof);
        auto other = theirs.find(dof);
        if (before == mine.end() || other == theirs.end()) {
          co.notes.push_back("'" + name + "' has no " + to_string(dof) + " on this model");
          continue;
        }
        if (is_ratio_dof(dof)) {
          if (std::abs(before->second) < 1e-12) continue;
          t.values[dof] = other->second * value / before->second;
        } else {
          t.values[dof] = other->second + (value - before->second);
        }
      }
      if (!t.values.empty()) transferred.push_back(std::move(t));
    }
    const Shape& s = model_->analysis.collection.shapes[static_cast<std::size_t>(j)];
    try {
      EditorUpdate update = evaluate(j, transferred, options_, deformer_of(j));
      co.V = std::move(update.V);
      co.deformed = !transferred.empty();
      for (const std::string& note : update.plan.notes) co.notes.push_back(note);
    } catch (const Error& e) {
      co.V = s.mesh.V;
      co.notes.push_back(std::string("kept its shape: ") + e.what());
    }
    out.push_back(std::move(co));
  }
  return out;
}

nlohmann::json EditorSession::describe() const {
  require_open();
  const AnalysisResult& a = model_->analysis;
  const auto index = static_cast<std::size_t>(shape_);
  const Shape& s = a.collection.shapes[index];
  const HandleModel& model = a.model;
  Mesh mesh = s.mesh;
  const auto& faces = a.segmentation.shapes[index].face_segment;
  mesh.labels.clear();
  for (int segment : faces) mesh.labels.push_back(a.segmentation.segment_names[static_cast<std::size_t>(segment)]);
  const HandleConfiguration configuration = handle_configuration(model, shape_);
  nlohmann::json handles = nlohmann::json::array();
  for (std::size_t h = 0; h < model.handles.size(); ++h) {
    if (configuration[h].empty()) continue;
    const Handle& handle = model.handles[h];
    nlohmann::json dofs = nlohmann::json::array();
    for (const DofStatistics& d : handle.dofs) {
      auto value = configuration[h].find(d.dof);
      if (value == configuration[h].end()) continue;
      dofs.push_back({{"dof", to_string(d.dof)},
                      {"state", to_string(d.state)},
                      {"mean", d.mean},
                      {"std", d.std},
                      {"min", d.min},
                      {"max", d.max},
                      {"range_min", d.range_min},
                      {"range_max", d.range_max},
                      {"value", value->second}});
    }
    nlohmann::json instances = nlohmann::json::array();
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    int count = 0;
    for (const HandleInstance& instance : handle.instances) {
      if (instance.shape != shape_) continue;
      const SegmentAbstraction& segment = a.co_constrained[index].segments.at(static_cast<std::size_t>(instance.segment));
      const Surface& surface = segment.surfaces.at(static_cast<std::size_t>(instance.surface));
      const Mesh part = sub_mesh(segment.volume, surface.faces);
      const Eigen::Vector3d c = area_centroid(part);
      centroid += c;
      ++count;
      instances.push_back({{"segment_index", instance.segment},
                           {"surface", instance.surface},
                           {"centroid", vector_json(c)},
                           {"mesh", payload_of(part)}});
    }
    if (count > 0) centroid /= count;
    const int anchor = h < model.anchors.size() ? model.anchors[h] : -1;
    handles.push_back({{"index", static_cast<int>(h)},
                       {"name", handle.name},
                       {"family", to_string(handle.family)},
                       {"anchor", anchor},
                       {"symmetric_pair", handle.symmetric_pair},
                       {"centroid", vector_json(centroid)},
                       {"dofs", dofs},
                       {"instances", instances}});
  }
  const double scale = index < model.shape_scale.size() ? model.shape_scale[index] : 1.0;
  return {{"shape", shape_},
          {"id", s.id},
          {"shape_scale", scale},
          {"vertices", s.mesh.V.rows()},
          {"constraints", to_string(options_.constraints)},
          {"mesh", payload_of(mesh)},
          {"handles", handles}};
}

Mesh EditorSession::deformed_mesh() const {
  require_open();
  const AnalysisResult& a = model_->analysis;
  const Shape& s = a.collection.shapes[static_cast<std::size_t>(shape_)];
  Mesh mesh;
  mesh.V = to_original(current_.V, s.frame);
  mesh.F = s.mesh.F;
  const auto& faces = a.segmentation.shapes[static_cast<std::size_t>(shape_)].face_segment;
  mesh.labels.reserve(faces.size());
  for (int segment : faces) mesh.labels.push_back(a.segmentation.segment_names[static_cast<std::size_t>(segment)]);
  return mesh;
}

}  // namespace cohandle
