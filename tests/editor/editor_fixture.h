#pragma once
// The editor's tests share one analysis: four generated cars (given labels, primitive fit, mean
// shift, lp, the influence deformer), made once per test program.
#include <cmath>
#include <memory>
#include <string>

#include "cohandle/editor/editor_model.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "support/plugin_stages.h"
#include "support/test_support.h"
#include "support/build_paths.h"

namespace cohandle::test {

/// The pipeline text of tests/editor/editor.yaml, which the browser test runs too.
inline const std::string kEditorPipeline = read_file(std::string(COHANDLE_SOURCE_DIR) + "/tests/editor/editor.yaml");

inline PluginHost& editor_host() { return build_plugin_host(); }

inline std::shared_ptr<const EditorModel> editor_model() {
  static std::shared_ptr<const EditorModel> model = [] {
    static TempDir dir;
    write_file(dir / "editor.yaml", kEditorPipeline);
    const Pipeline pipeline = load_pipeline(dir / "editor.yaml", {}, editor_host());
    EditorModelOptions options;
    options.quiet = true;
    options.threads = 2;
    return make_editor_model(pipeline, editor_host(), options);
  }();
  return model;
}

/// A handle of shape 0 and one of its DOFs in `state` ("free" / "ranged" / "fixed"), preferring
/// r and the spans (a span that is 0 on shape 0, a plane's extent along its normal, does not
/// count: scaling it changes nothing); {-1, Tx} when there is none.
inline std::pair<int, Dof> find_dof(const EditorModel& model, const std::string& state) {
  const HandleModel& m = model.analysis.model;
  std::pair<int, Dof> fallback{-1, Dof::Tx};
  for (std::size_t h = 0; h < m.handles.size(); ++h) {
    bool on_shape = false;
    for (const HandleInstance& i : m.handles[h].instances) on_shape = on_shape || i.shape == 0;
    if (!on_shape) continue;
    for (const DofStatistics& d : m.handles[h].dofs) {
      if (to_string(d.state) != state) continue;
      bool defined = false;
      for (const HandleInstance& i : m.handles[h].instances) {
        const auto v = i.values.find(d.dof);
        defined = defined || (i.shape == 0 && v != i.values.end() && std::abs(v->second) > 1e-9);
      }
      if (!defined) continue;
      if (d.dof == Dof::R || d.dof == Dof::Sx || d.dof == Dof::Sy || d.dof == Dof::Sz) return {static_cast<int>(h), d.dof};
      if (fallback.first < 0) fallback = {static_cast<int>(h), d.dof};
    }
  }
  return fallback;
}

}  // namespace cohandle::test
