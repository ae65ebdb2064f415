// EditorSession: one client's edits, propagated and deformed; undo and redo; locked DOFs;
// constraints modes; the co-deformation of the collection.
#include "cohandle/editor/editor_session.h"

#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/pipeline/run_pipeline.h"
#include "cohandle/propagate/handle_configuration.h"
#include "editor_fixture.h"

namespace cohandle {
namespace {

using test::editor_model;
using test::find_dof;

double value_on_shape0(const EditorModel& model, int handle, Dof dof) {
  return handle_configuration(model.analysis.model, 0)[static_cast<std::size_t>(handle)].at(dof);
}

// A value 15 % from the current one (r, spans), or 0.02 away (positions, angles in degrees: 2°).
double changed(Dof dof, double value) {
  if (dof == Dof::R || dof == Dof::L || dof == Dof::Sx || dof == Dof::Sy || dof == Dof::Sz) return value * 1.15;
  if (dof == Dof::Rx || dof == Dof::Ry || dof == Dof::Rz) return value + 2.0;
  return value + 0.02;
}

TEST(EditorSession, open_shows_the_model_as_it_is) {
  auto model = editor_model();
  EditorSession session(model);
  EXPECT_EQ(session.shape(), -1);
  EXPECT_THROW(session.describe(), InputError);
  session.open(0);
  EXPECT_EQ(session.shape(), 0);
  EXPECT_TRUE(session.current().V == model->analysis.collection.shapes[0].mesh.V);
  EXPECT_FALSE(session.can_undo());
  const nlohmann::json d = session.describe();
  EXPECT_EQ(d.at("id"), model->shape_ids[0]);
  ASSERT_FALSE(d.at("handles").empty());
  for (const auto& h : d.at("handles")) {
    EXPECT_FALSE(h.at("instances").empty()) << h.at("name");
    for (const auto& dof : h.at("dofs")) {
      EXPECT_LE(dof.at("range_min").get<double>(), dof.at("range_max").get<double>());
      EXPECT_TRUE(dof.at("state") == "free" || dof.at("state") == "fixed" || dof.at("state") == "ranged");
    }
  }
  EXPECT_THROW(session.open(99), InputError);
  EXPECT_EQ(session.shape(), 0);
}

TEST(EditorSession, an_edit_moves_vertices_and_undo_restores_them_exactly) {
  auto model = editor_model();
  const auto [handle, dof] = find_dof(*model, "free");
  ASSERT_GE(handle, 0) << "no free DOF on the first model";
  EditorSession session(model);
  session.open(0);
  const MatrixX3d original = session.current().V;
  const double value = changed(dof, value_on_shape0(*model, handle, dof));
  const EditorUpdate& update = session.set_values(handle, {{dof, value}}, true);
  EXPECT_GT((update.V - original).cwiseAbs().maxCoeff(), 1e-6);
  bool user_edited = false;
  for (const PlannedHandle& h : update.plan.handles) {
    if (h.handle == handle) user_edited = h.role == HandleRole::UserEdited && std::abs(h.values.at(to_string(dof)) - value) < 1e-9;
  }
  EXPECT_TRUE(user_edited);
  EXPECT_FALSE(update.request.targets.empty());
  const MatrixX3d edited = update.V;
  ASSERT_TRUE(session.can_undo());
  ASSERT_TRUE(session.undo());
  EXPECT_TRUE(session.current().V == original);
  EXPECT_TRUE(session.values().empty());
  EXPECT_FALSE(session.undo());
  ASSERT_TRUE(session.redo());
  EXPECT_TRUE(session.current().V.isApprox(edited, 1e-9));
  EXPECT_FALSE(session.redo());
}

TEST(EditorSession, the_steps_of_one_drag_are_one_undo_step) {
  auto model = editor_model();
  const auto [handle, dof] = find_dof(*model, "free");
  ASSERT_GE(handle, 0);
  EditorSession session(model);
  session.open(0);
  const MatrixX3d original = session.current().V;
  const double v0 = value_on_shape0(*model, handle, dof);
  session.set_values(handle, {{dof, v0 + 0.3 * (changed(dof, v0) - v0)}}, true);
  session.set_values(handle, {{dof, v0 + 0.6 * (changed(dof, v0) - v0)}}, false);
  session.set_values(handle, {{dof, changed(dof, v0)}}, false);
  ASSERT_EQ(session.values().size(), 1u);
  EXPECT_DOUBLE_EQ(session.values()[0].values.at(dof), changed(dof, v0));
  ASSERT_TRUE(session.undo());
  EXPECT_TRUE(session.current().V == original);
  EXPECT_FALSE(session.can_undo());
}

TEST(EditorSession, a_locked_dof_is_refused_and_nothing_changes) {
  auto model = editor_model();
  const auto [handle, dof] = find_dof(*model, "fixed");
  ASSERT_GE(handle, 0) << "no fixed DOF on the first model";
  EditorSession session(model);
  session.open(0);
  const MatrixX3d before = session.current().V;
  const double value = changed(dof, value_on_shape0(*model, handle, dof));
  EXPECT_THROW(session.set_values(handle, {{dof, value}}, true), InputError);
  EXPECT_TRUE(session.current().V == before);
  EXPECT_FALSE(session.can_undo());
  EXPECT_TRUE(session.values().empty());
  // Bad input of every other kind changes nothing either.
  EXPECT_THROW(session.set_values(-1, {{dof, value}}, true), InputError);
  EXPECT_THROW(session.set_values(static_cast<int>(model->analysis.model.handles.size()), {{dof, value}}, true), InputError);
  EXPECT_THROW(session.set_values(handle, {}, true), InputError);
  EXPECT_THROW(session.set_values(handle, {{dof, std::nan("")}}, true), InputError);
  EXPECT_FALSE(session.can_undo());

  // With constraints off the same value is accepted; back to on is refused while it stands.
  session.set_constraints(ConstraintsMode::Off);
  session.set_values(handle, {{dof, value}}, true);
  EXPECT_GT((session.current().V - before).cwiseAbs().maxCoeff(), 1e-6);
  const MatrixX3d edited = session.current().V;
  EXPECT_THROW(session.set_constraints(ConstraintsMode::On), InputError);
  EXPECT_EQ(session.constraints(), ConstraintsMode::Off);
  EXPECT_TRUE(session.current().V == edited);
}

TEST(EditorSession, sessions_are_independent_and_deterministic) {
  auto model = editor_model();
  const auto [handle, dof] = find_dof(*model, "free");
  ASSERT_GE(handle, 0);
  EditorSession a(model), b(model), c(model);
  a.open(0);
  b.open(0);
  c.open(0);
  const double value = changed(dof, value_on_shape0(*model, handle, dof));
  a.set_values(handle, {{dof, value}}, true);
  EXPECT_TRUE(b.current().V == model->analysis.collection.shapes[0].mesh.V);
  c.set_values(handle, {{dof, value}}, true);
  EXPECT_TRUE(a.current().V == c.current().V);
}

TEST(EditorSession, co_deformation_drives_the_other_models) {
  auto model = editor_model();
  const auto [handle, dof] = find_dof(*model, "free");
  ASSERT_GE(handle, 0);
  EditorSession session(model);
  session.open(0);
  session.set_values(handle, {{dof, changed(dof, value_on_shape0(*model, handle, dof))}}, true);
  const std::vector<CoDeformation> all = session.co_deform();
  ASSERT_EQ(all.size(), model->shape_ids.size() - 1);
  int deformed = 0;
  for (const CoDeformation& co : all) {
    const MatrixX3d& rest = model->analysis.collection.shapes[static_cast<std::size_t>(co.shape)].mesh.V;
    ASSERT_EQ(co.V.rows(), rest.rows());
    if (co.deformed) {
      ++deformed;
      EXPECT_GT((co.V - rest).cwiseAbs().maxCoeff(), 1e-6) << model->shape_ids[static_cast<std::size_t>(co.shape)];
    }
  }
  EXPECT_GE(deformed, 1);
}

// The editor computes what `cohandle run` computes for the same edit as a pipeline task.
TEST(EditorSession, an_edit_gives_the_mesh_a_pipeline_task_gives) {
  auto model = editor_model();
  const auto [handle, dof] = find_dof(*model, "free");
  ASSERT_GE(handle, 0);
  const std::string& name = model->analysis.model.handles[static_cast<std::size_t>(handle)].name;
  const double value = changed(dof, value_on_shape0(*model, handle, dof));
  EditorSession session(model);
  session.open(0);
  session.set_values(handle, {{dof, value}}, true);
  const Mesh edited = session.deformed_mesh();

  test::TempDir dir;
  char number[64];
  std::snprintf(number, sizeof number, "%.17g", value);
  test::write_file(dir / "task.yaml", test::kEditorPipeline + "tasks:\n  - edit: { shape: " + model->shape_ids[0] +
                                          ", handle: \"" + name + "\", set: { " + to_string(dof) + ": " + number + " } }\n");
  const Pipeline pipeline = load_pipeline(dir / "task.yaml", {}, test::editor_host());
  RunOptions run;
  run.out_dir = dir / "out";
  run.quiet = true;
  run.threads = 2;
  run_pipeline(pipeline, test::editor_host(), run);
  const Mesh expected = read_mesh(dir / ("out/edits/0-" + model->shape_ids[0] + "/deformed.obj"));
  ASSERT_EQ(expected.V.rows(), edited.V.rows());
  EXPECT_LT((expected.V - edited.V).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(EditorSession, the_exported_mesh_is_in_file_coordinates_with_segment_labels) {
  auto model = editor_model();
  EditorSession session(model);
  session.open(1);
  const Mesh mesh = session.deformed_mesh();
  const Shape& shape = model->analysis.collection.shapes[1];
  EXPECT_EQ(mesh.V.rows(), shape.mesh.V.rows());
  EXPECT_TRUE(mesh.V.isApprox(to_original(shape.mesh.V, shape.frame)));
  ASSERT_EQ(mesh.labels.size(), static_cast<std::size_t>(shape.mesh.F.rows()));
  EXPECT_FALSE(mesh.labels[0].empty());
}

// The 19 cars of the default pipeline split some spoiler surfaces into two clusters; the editor
// edits the numbered one ("<name>#2") on a model that has it, like any other handle.
TEST(EditorSession, a_numbered_handle_of_a_split_cluster_is_edited_on_its_own) {
  test::TempDir dir;
  std::string text = test::read_file(std::string(COHANDLE_SOURCE_DIR) + "/pipelines/yk14-cars.yaml");
  text.replace(text.find("output:"), 0, "  propagate: { plugin: lp }\n  deform: { plugin: influence }\n");
  test::write_file(dir / "p.yaml", text);
  EditorModelOptions options;
  options.quiet = true;
  options.threads = 2;
  auto model = make_editor_model(load_pipeline(dir / "p.yaml", {}, test::editor_host()), test::editor_host(), options);
  const HandleModel& m = model->analysis.model;
  int handle = -1, shape = -1;
  Dof dof = Dof::Tx;
  for (std::size_t h = 0; h < m.handles.size() && handle < 0; ++h) {
    const std::string& name = m.handles[h].name;
    if (numbered_handle_base(name).empty()) continue;
    for (const DofStatistics& d : m.handles[h].dofs) {
      if (d.state == DofState::Fixed || (d.dof != Dof::Sx && d.dof != Dof::Sy && d.dof != Dof::Sz)) continue;
      for (const HandleInstance& i : m.handles[h].instances) {
        const auto v = i.values.find(d.dof);
        if (v == i.values.end() || std::abs(v->second) < 1e-6) continue;
        handle = static_cast<int>(h);
        shape = i.shape;
        dof = d.dof;
      }
      if (handle >= 0) break;
    }
  }
  ASSERT_GE(handle, 0) << "no numbered handle with a free span: nothing to test";
  EditorSession session(model);
  session.open(shape);
  const MatrixX3d original = session.current().V;
  const double value = handle_configuration(m, shape)[static_cast<std::size_t>(handle)].at(dof) * 1.15;
  const EditorUpdate& update = session.set_values(handle, {{dof, value}}, true);
  EXPECT_GT((update.V - original).cwiseAbs().maxCoeff(), 1e-6) << m.handles[static_cast<std::size_t>(handle)].name;
  bool user_edited = false;
  for (const PlannedHandle& h : update.plan.handles) user_edited = user_edited || (h.handle == handle && h.role == HandleRole::UserEdited);
  EXPECT_TRUE(user_edited) << m.handles[static_cast<std::size_t>(handle)].name;
}

}  // namespace
}  // namespace cohandle
