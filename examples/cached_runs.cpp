// Runs one pipeline twice against a stage cache (docs/cache.md) and prints, per stage, whether
// its result was computed or loaded: the second run loads every stage. The same as
// `cohandle run p.yaml --cache DIR` twice, as library calls.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "cohandle/pipeline/pipeline.h"
#include "cohandle/pipeline/run_pipeline.h"
#include "cohandle/plugin/plugin_host.h"

int main() {
  namespace fs = std::filesystem;
  std::string folder = (fs::temp_directory_path() / "cohandle-cached-runs-XXXXXX").string();
  if (mkdtemp(folder.data()) == nullptr) return 1;
  const fs::path dir = folder;
  int status = 0;
  try {
    std::ofstream(dir / "p.yaml") << "version: 1\nname: cached\n"
                                     "collection: { generate: cars, count: 4, seed: 5 }\n"
                                     "stages:\n"
                                     "  segment: { plugin: given-labels }\n"
                                     "  abstract: { plugin: primitive-fit }\n"
                                     "  cluster: { plugin: gmm }\n"
                                     "output: { segments: false }\n";
    cohandle::PluginHost::Options host_options;
    host_options.search_path = cohandle::plugin_search_path({});
    cohandle::PluginHost host(host_options);
    const cohandle::Pipeline pipeline = cohandle::load_pipeline((dir / "p.yaml").string(), {}, host);
    cohandle::RunOptions options;
    options.quiet = true;
    options.cache_dir = (dir / "cache").string();
    for (int run = 0; run < 2; ++run) {
      options.out_dir = (dir / ("run-" + std::to_string(run))).string();
      const cohandle::RunSummary summary = cohandle::run_pipeline(pipeline, host, options);
      std::printf("run %d:", run);
      for (const auto& stage : summary.results.at("stages")) {
        if (!stage.contains("cached")) continue;
        const bool cached = stage.at("cached").get<bool>();
        std::printf(" %s %s", stage.at("stage").get<std::string>().c_str(), cached ? "loaded" : "computed");
        if (cached != (run == 1)) status = 1;  // the first run computes everything, the second loads it
      }
      std::printf("\n");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    status = 1;
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return status;
}
