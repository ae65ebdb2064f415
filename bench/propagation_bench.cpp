// One propagation (YK14 Eq. 4) on generated car collections of 20 and 100 models: a pipeline
// per collection size and solver learns the handle model, then answers a series of edits (a
// wheel radius, a body length, a roof height, on different models); the figures are the medians
// over those edits of the solver's time (edit_plan.json `seconds`) and of the model's handle count.
//
// Usage: propagation_bench [MODELS...]   (default: 20 100)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "support/build_paths.h"

namespace fs = std::filesystem;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string pipeline_text(int models, const std::string& solver, const fs::path& out) {
  std::ostringstream y;
  y << "version: 1\nname: propagation-bench\nseed: 1\n"
    << "collection: { generate: cars, count: " << models << ", seed: 3 }\n"
    << "stages:\n"
    << "  segment: { plugin: given-labels }\n"
    << "  abstract: { plugin: primitive-fit }\n"
    << "  cluster: { plugin: constrained-mean-shift }\n"
    << "  propagate: { plugin: " << solver << " }\n"
    << "  propagation: { constraints: ranges }\n"
    << "tasks:\n";
  const char* edits[] = {"{ handle: \"wheel-front-left:radial\", set: { r: \"+15%\" } }",
                         "{ handle: \"wheel-back-right:radial\", set: { r: \"-10%\" } }",
                         "{ handle: \"body:+z\", set: { tz: \"+0.02\" } }"};
  for (int k = 0; k < 12; ++k) {
    char shape[32];
    std::snprintf(shape, sizeof shape, "car-%02d", 1 + (k * 7) % models);
    std::string e = edits[k % 3];
    e.insert(1, " shape: " + std::string(shape) + ",");
    y << "  - edit: " << e << "\n";
  }
  y << "output: { dir: \"" << out.string() << "\", segments: false }\n";
  return y.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
  if (sizes.empty()) sizes = {20, 100};
  const fs::path exe = fs::path(COHANDLE_BINARY_DIR) / "bin" / "cohandle";
  const fs::path work = fs::temp_directory_path() / ("cohandle-propagation-bench-" + std::to_string(::getpid()));
  fs::create_directories(work);
  std::vector<std::string> figures;
  std::printf("%-8s %-8s %8s %12s %12s %10s %s\n", "models", "solver", "edits", "ms median", "ms max", "handles", "status");
  for (int models : sizes) {
    for (const std::string solver : {"sqp", "ceres", "he-sun", "lp"}) {
      const fs::path dir = work / (std::to_string(models) + "-" + solver);
      const fs::path file = work / (std::to_string(models) + "-" + solver + ".yaml");
      std::ofstream(file) << pipeline_text(models, solver, dir);
      const std::string command = "\"" + exe.string() + "\" run \"" + file.string() + "\" --quiet > \"" +
                                  (work / "log.txt").string() + "\" 2>&1";
      if (std::system(command.c_str()) != 0) {
        std::ifstream log(work / "log.txt");
        std::cerr << "the pipeline failed:\n" << log.rdbuf() << "\n";
        return 1;
      }
      std::vector<double> ms, handles;
      int converged = 0, edits = 0;  // per plan: status and the model's handle count
      for (const auto& entry : fs::directory_iterator(dir / "edits")) {
        std::ifstream in(entry.path() / "edit_plan.json");
        const nlohmann::json plan = nlohmann::json::parse(in);
        ms.push_back(1000.0 * plan.at("seconds").get<double>());
        handles.push_back(static_cast<double>(plan.at("handles").size()));
        converged += plan.at("status") == "converged" ? 1 : 0;
        ++edits;
      }
      const double med = median(ms);
      std::printf("%-8d %-8s %8d %12.3f %12.3f %10.0f %d/%d converged\n", models, solver.c_str(), edits, med,
                  *std::max_element(ms.begin(), ms.end()), median(handles), converged, edits);
      figures.push_back("propagate." + solver + ".ms_median." + std::to_string(models) + "=" + std::to_string(med));
      // The headline figure is the shipped pipelines' solver's.
      if (solver == "lp") figures.push_back("propagate.ms_median." + std::to_string(models) + "=" + std::to_string(med));
    }
  }
  for (const std::string& f : figures) std::printf("%s\n", f.c_str());
  fs::remove_all(work);
  return 0;
}
