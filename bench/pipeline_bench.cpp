// Collection loading and segmentation throughput: the real kenney-cars folder and generated
// cars at several densities, with 1 thread and with all cores.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "cohandle/core/parallel.h"
#include "cohandle/pipeline/run_pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/segmenter.h"
#include "support/build_paths.h"

namespace {

double seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Row {
  std::string name;
  int threads;
  std::size_t shapes;
  std::size_t faces;
  double load_s;
  double segment_s;
};

}  // namespace

int main(int argc, char** argv) {
  std::string data = argc > 1 ? argv[1] : std::string(COHANDLE_SHARED_DATA_DIR) + "/kenney-cars";
  cohandle::PluginHost::Options host_options;
  host_options.search_path = cohandle::plugin_search_path({});
  cohandle::PluginHost host(host_options);
  auto segmenter = std::dynamic_pointer_cast<cohandle::Segmenter>(
      host.create(cohandle::StageKind::Segment, "given-labels", {{"missing", "error"}, {"single_segment_name", "whole"}}));

  std::vector<std::pair<std::string, cohandle::CollectionSpec>> inputs;
  cohandle::CollectionSpec kenney;
  kenney.path = data;
  kenney.labels = "obj-groups";
  inputs.push_back({"kenney", kenney});
  for (double density : {1.0, 10.0}) {
    cohandle::CollectionSpec gen;
    gen.generate = "cars";
    gen.count = 20;
    gen.seed = 1;
    gen.density = density;
    inputs.push_back({"cars_d" + std::to_string(static_cast<int>(density)), gen});
  }

  std::vector<Row> rows;
  const int all = cohandle::resolve_threads(0);
  for (const auto& [name, spec] : inputs) {
    for (int threads : {1, all}) {
      auto t0 = std::chrono::steady_clock::now();
      cohandle::Collection c = cohandle::load_collection(spec, threads, true);
      double load_s = seconds(t0);
      std::size_t faces = 0;
      for (const auto& s : c.shapes) faces += static_cast<std::size_t>(s.mesh.F.rows());
      cohandle::StageContext context;
      context.threads = threads;
      auto t1 = std::chrono::steady_clock::now();
      cohandle::Segmentation seg = segmenter->segment(c, context);
      double segment_s = seconds(t1);
      rows.push_back({name, threads, c.shapes.size(), faces, load_s, segment_s});
      if (all == 1) break;
    }
  }

  std::printf("%-10s %7s %7s %10s %10s %10s\n", "input", "threads", "shapes", "faces", "load s", "segment s");
  for (const Row& r : rows) {
    std::printf("%-10s %7d %7zu %10zu %10.4f %10.4f\n", r.name.c_str(), r.threads, r.shapes, r.faces, r.load_s,
                r.segment_s);
  }
  for (const Row& r : rows) {
    std::string key = "pipeline." + r.name + ".t" + std::to_string(r.threads);
    std::printf("%s.load_s=%.6f\n%s.segment_s=%.6f\n%s.faces=%zu\n", key.c_str(), r.load_s, key.c_str(), r.segment_s,
                key.c_str(), r.faces);
  }
  return 0;
}
