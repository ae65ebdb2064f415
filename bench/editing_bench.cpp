// Editing accuracy against ground truth (docs/applications.md): pipelines/evaluate-cars.yaml and
// evaluate-scooters.yaml through evaluate_pipeline (20 edits each), the propagated edits and the
// no-propagation baseline scored by the symmetric Chamfer distance to the generator's rebuilds.
// Prints a table, then edit.chamfer_to_truth.<family>= and edit.chamfer_no_propagation.<family>=.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "cohandle/evaluate/evaluate_edits.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/plugin/plugin_host.h"

int main() {
  namespace fs = std::filesystem;
  cohandle::PluginHost::Options host_options;
  host_options.search_path = cohandle::plugin_search_path({});
  cohandle::PluginHost host(host_options);
  const fs::path out = fs::temp_directory_path() / ("cohandle-editing-bench-" + std::to_string(::getpid()));
  std::vector<cohandle::Evaluation> results;
  for (const char* family : {"cars", "scooters"}) {
    const std::string file = std::string(COHANDLE_SOURCE_DIR) + "/pipelines/evaluate-" + family + ".yaml";
    const cohandle::Pipeline pipeline = cohandle::load_pipeline(file, {}, host);
    cohandle::RunOptions options;
    options.quiet = true;
    options.out_dir = (out / family).string();
    results.push_back(cohandle::evaluate_pipeline(pipeline, host, options));
  }
  std::error_code ec;
  fs::remove_all(out, ec);
  std::printf("%-10s %-9s %6s %18s %24s %18s %12s\n", "family", "deformer", "edits", "chamfer_to_truth",
              "chamfer_no_propagation", "chamfer_unedited", "ratio");
  for (const auto& r : results) {
    std::printf("%-10s %-9s %6zu %18.6f %24.6f %18.6f %12.3f\n", r.family.c_str(), r.deformer.c_str(), r.edits.size(),
                r.chamfer_to_truth, r.chamfer_no_propagation, r.chamfer_unedited,
                r.chamfer_to_truth / r.chamfer_no_propagation);
  }
  for (const auto& r : results) {
    std::printf("edit.chamfer_to_truth.%s=%.6f\n", r.family.c_str(), r.chamfer_to_truth);
    std::printf("edit.chamfer_no_propagation.%s=%.6f\n", r.family.c_str(), r.chamfer_no_propagation);
    std::printf("edit.chamfer_unedited.%s=%.6f\n", r.family.c_str(), r.chamfer_unedited);
  }
  return 0;
}
