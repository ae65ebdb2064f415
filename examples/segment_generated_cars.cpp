// Generates a small family of cars, segments it with the given-labels plugin through the plugin
// host, and prints the segments it found. The same steps `cohandle run pipelines/demo.yaml`
// takes, as library calls.
#include <cstdio>

#include "cohandle/generate/generator.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/segmenter.h"

int main() {
  try {
    cohandle::GenerateOptions options;
    options.family = "cars";
    options.count = 4;
    options.seed = 7;
    cohandle::Collection cars = cohandle::generate_collection(options);

    cohandle::PluginHost::Options host_options;
    host_options.search_path = cohandle::plugin_search_path({});
    cohandle::PluginHost host(host_options);
    auto stage = host.create(cohandle::StageKind::Segment, "given-labels", {{"missing", "error"},
                                                                            {"single_segment_name", "whole"}});
    auto segmenter = std::dynamic_pointer_cast<cohandle::Segmenter>(stage);
    cohandle::Segmentation segmentation = segmenter->segment(cars, cohandle::StageContext{});

    std::printf("%zu shapes, %zu segments:\n", cars.shapes.size(), segmentation.segment_names.size());
    for (const std::string& name : segmentation.segment_names) std::printf("  %s\n", name.c_str());
    for (const auto& [a, b] : segmentation.symmetric_pairs) {
      std::printf("mirrored: %s <-> %s\n", segmentation.segment_names[a].c_str(), segmentation.segment_names[b].c_str());
    }
    return segmentation.segment_names.empty() ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
