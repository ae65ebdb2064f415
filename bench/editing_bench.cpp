// Editing accuracy against ground truth (docs/applications.md): pipelines/evaluate-cars.yaml and
// evaluate-scooters.yaml through evaluate_pipeline (20 edits each), the propagated edits and the
// no-propagation baseline scored by the symmetric Chamfer distance to the generator's rebuilds.
// Each family also with the influence deformer and with 'constraints: on'. Prints a table, then
// edit.chamfer_to_truth.<family>= and edit.chamfer_no_propagation.<family>= (the shipped
// pipelines: arap, constraints: ranges) and the same per <family>.<deformer>.<constraints>; for the
// shipped pipelines also the co-deformation and the style transfers toward the family's
// evaluation style (edit.style_transfer.chamfer_to_truth.<family>= and its baselines).
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "cohandle/evaluate/evaluate_edits.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "support/build_paths.h"

int main() {
  namespace fs = std::filesystem;
  cohandle::PluginHost::Options host_options;
  host_options.search_path = cohandle::plugin_search_path({});
  cohandle::PluginHost host(host_options);
  const fs::path out = fs::temp_directory_path() / ("cohandle-editing-bench-" + std::to_string(::getpid()));
  struct Variant {
    std::string family, deformer, constraints;
    cohandle::Evaluation evaluation;
  };
  // The shipped pipelines first (arap, constraints: ranges), then each deformer and constraint mode.
  std::vector<Variant> variants;
  for (const char* family : {"cars", "scooters"}) {
    for (const char* deformer : {"arap", "influence"}) {
      for (const char* constraints : {"ranges", "on"}) variants.push_back({family, deformer, constraints, {}});
    }
  }
  for (Variant& v : variants) {
    const std::string file = std::string(COHANDLE_SOURCE_DIR) + "/pipelines/evaluate-" + v.family + ".yaml";
    const cohandle::Pipeline pipeline = cohandle::load_pipeline(
        file, {"stages.deform.plugin=" + v.deformer, "stages.propagation.constraints=" + v.constraints}, host);
    cohandle::RunOptions options;
    options.quiet = true;
    options.out_dir = (out / (v.family + "-" + v.deformer + "-" + v.constraints)).string();
    v.evaluation = cohandle::evaluate_pipeline(pipeline, host, options);
  }
  std::error_code ec;
  fs::remove_all(out, ec);
  std::printf("%-10s %-10s %-12s %6s %18s %24s %18s %8s\n", "family", "deformer", "constraints", "edits",
              "chamfer_to_truth", "chamfer_no_propagation", "chamfer_unedited", "ratio");
  for (const Variant& v : variants) {
    const cohandle::Evaluation& r = v.evaluation;
    std::printf("%-10s %-10s %-12s %6zu %18.6f %24.6f %18.6f %8.3f\n", v.family.c_str(), v.deformer.c_str(),
                v.constraints.c_str(), r.edits.size(), r.chamfer_to_truth, r.chamfer_no_propagation, r.chamfer_unedited,
                r.chamfer_to_truth / r.chamfer_no_propagation);
  }
  for (const Variant& v : variants) {
    const cohandle::Evaluation& r = v.evaluation;
    if (v.deformer == "arap" && v.constraints == "ranges") {  // the shipped pipelines: the headline figures
      std::printf("edit.chamfer_to_truth.%s=%.6f\n", r.family.c_str(), r.chamfer_to_truth);
      std::printf("edit.chamfer_no_propagation.%s=%.6f\n", r.family.c_str(), r.chamfer_no_propagation);
      std::printf("edit.chamfer_unedited.%s=%.6f\n", r.family.c_str(), r.chamfer_unedited);
      std::printf("edit.co_deform.chamfer_to_truth.%s=%.6f\n", r.family.c_str(), r.co_deform_chamfer_to_truth);
      std::printf("edit.style_transfer.chamfer_to_truth.%s=%.6f\n", r.family.c_str(), r.style_chamfer_to_truth);
      std::printf("edit.style_transfer.chamfer_unedited.%s=%.6f\n", r.family.c_str(), r.style_chamfer_unedited);
      std::printf("edit.style_transfer.likelihood.chamfer_to_truth.%s=%.6f\n", r.family.c_str(),
                  r.style_likelihood_chamfer_to_truth);
    }
    const std::string variant = r.family + "." + v.deformer + "." + v.constraints;
    std::printf("edit.chamfer_to_truth.%s=%.6f\n", variant.c_str(), r.chamfer_to_truth);
    std::printf("edit.chamfer_no_propagation.%s=%.6f\n", variant.c_str(), r.chamfer_no_propagation);
  }
  return 0;
}
