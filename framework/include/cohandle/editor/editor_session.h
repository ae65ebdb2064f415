#pragma once
// EditorSession: one client's state in the interactive editor (docs/editor.md): the model it
// edits, the DOF values it has set, its undo and redo stacks, the constraints mode, and its own
// prepared deformers (YK14 §4.4-§5: every change is propagated over the handles, then the
// deformer — prepared once per model — solves for the mesh).
//
// Precompute, then solve: open() prepares the deformer of the model (the expensive part, once
// per model and session); each set_values() is one propagation and one deformer solve.
// Not thread-safe: one call at a time per session (EditorApi serialises them); sessions share
// only the const EditorModel and may run concurrently.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/editor/editor_model.h"
#include "cohandle/model/edit.h"
#include "cohandle/stages/deformer.h"

namespace cohandle {

/// The user's DOF values of one handle (absolute, in the DOF's units: the statistics frame for
/// lengths, degrees for angles), in the order the user set handles (the later one wins when two
/// adjacent handles are set, YK14 §4.4).
struct EditedHandle {
  int handle = -1;
  std::map<Dof, double> values;
};

/// The state a change leads to, and what it cost.
struct EditorUpdate {
  MatrixX3d V;  ///< the deformed model, one row per vertex of Shape::mesh, normalised frame
  /// The propagation's plan; with no user values, an empty plan (no handles moved) and V the
  /// model's own vertices.
  EditPlan plan;
  DeformRequest request;          ///< where the deformer was asked to put each handle surface
  double propagate_seconds = 0.0;
  double deform_seconds = 0.0;
  double total_seconds = 0.0;  ///< propagation, deformation and the bookkeeping around them
};

/// One model of the co-deformation view: the same edit applied to another model of the collection.
struct CoDeformation {
  int shape = -1;
  MatrixX3d V;                      ///< normalised frame of that model
  std::vector<std::string> notes;   ///< values that could not be transferred, or why the model kept its shape
  bool deformed = false;
};

class COHANDLE_EXPORT EditorSession {
 public:
  /// A session on `model`; no model is open until open(). Throws PluginError when the stages
  /// cannot be made.
  explicit EditorSession(std::shared_ptr<const EditorModel> model);
  ~EditorSession();

  /// Opens model `shape` (collection index): forgets the values, undo and redo of the previous
  /// one, prepares its deformer (once per session and model). Throws InputError for an index
  /// outside the collection, or when the deformer cannot be prepared (PluginError for a plugin
  /// failure).
  void open(int shape);
  /// The open model's index, or -1.
  int shape() const { return shape_; }

  /// The open model for the page: its mesh (normalised frame, faces labelled by segment), its
  /// shape_scale, and per handle present on it: name, family, role colours' inputs (anchor,
  /// symmetric pair), per DOF its state, statistics, ±range and value on this model, and per
  /// instance its surface's mesh and centroid (docs/editor.md lists the fields). Throws
  /// InputError when no model is open.
  nlohmann::json describe() const;

  /// Sets handle `handle`'s DOFs to `values` (absolute; other DOFs of the handle keep what
  /// they had), propagates and deforms. `new_step`: this value starts a new undo step (the first
  /// event of a drag, a typed value); otherwise it replaces the current step (the rest of a drag).
  /// Throws InputError, and changes nothing, for: no open model, a handle index outside the
  /// model or absent from the open model, a DOF the handle does not have, a non-finite value,
  /// a value the constraints mode refuses (a fixed DOF or a ranged one beyond its range with
  /// constraints on) or outside a hard bound (r, l > 0, spans >= 0). PluginError when the
  /// propagator or deformer fails (nothing changes either).
  const EditorUpdate& set_values(int handle, const std::map<Dof, double>& values, bool new_step);

  /// Back to the state before the last step (the model's own vertices when it was the first);
  /// false, changing nothing, when there is nothing to undo.
  bool undo();
  /// The step undo() took back; false when there is none.
  bool redo();
  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }

  /// Changes the constraints mode (YK14 §4.3: off, on, ranges) and propagates the current values
  /// again under it. Throws InputError, keeping the old mode, when the current values are not
  /// allowed under the new one.
  void set_constraints(ConstraintsMode mode);
  ConstraintsMode constraints() const { return options_.constraints; }

  /// The current state (the last successful change; after open(), the model as it is).
  const EditorUpdate& current() const { return current_; }
  /// The user's values, in the order they were set.
  const std::vector<EditedHandle>& values() const { return values_; }

  /// The current edit applied to every other model of the collection: each user value becomes
  /// the same change on that model's handle (translations and angles by their difference,
  /// spans, r and l by their ratio), propagated and deformed with a deformer prepared for that
  /// model (once per session). A model without the handle, or whose propagation refuses the
  /// values, keeps its shape and says why in its notes. Throws InputError when no model is open.
  std::vector<CoDeformation> co_deform();

  /// The deformed open model in the file's coordinates, faces labelled by segment name.
  /// Throws InputError when no model is open.
  Mesh deformed_mesh() const;

 private:
  EditorUpdate evaluate(int shape, const std::vector<EditedHandle>& values, const PropagationOptions& options,
                        DeformSession& session) const;
  DeformSession& deformer_of(int shape);
  void require_open() const;

  std::shared_ptr<const EditorModel> model_;
  std::shared_ptr<Propagator> propagator_;
  std::shared_ptr<Deformer> deformer_;
  std::map<int, std::unique_ptr<DeformSession>> sessions_;  // per model, prepared once
  PropagationOptions options_;
  int shape_ = -1;
  std::vector<EditedHandle> values_;
  std::vector<std::vector<EditedHandle>> undo_, redo_;
  EditorUpdate current_;
};

}  // namespace cohandle
