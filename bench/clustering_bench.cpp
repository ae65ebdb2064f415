// YK14 Fig. 6: constrained mean-shift against the semi-supervised GMM (and any other installed
// clusterer of the list), accuracy and time against the number of models. Generated cars and
// airplanes of 5, 10, 20, 50 and 100 models run the analysis of pipelines/yk14-*.yaml up to the
// cluster stage (given labels, primitive-fit at 90 % coverage, default seeds and features); each
// clusterer then runs on the same prepared input. Accuracy and ARI are against the ground-truth
// classes results.json's cluster.accuracy uses (surface_truth_classes); `seconds` is the
// clusterer's call alone, as in the paper's time plot, the shared preparation (seeds and
// features) is listed separately. Besides the installed clusterers with their defaults:
// `constrained-mean-shift-h0.03` (bandwidth 0.03, which keeps some cross-part merges),
// `gmm-full` (full covariances) and `gmm-truth-order` (order fixed to the number of
// ground-truth classes present).
//
// Usage: clustering_bench [--max-models N] [--threads T]
//   --max-models N  skip collections larger than N (default 100: the full figure)
//   --threads T     worker threads (default 0: all cores)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/core/parallel.h"
#include "cohandle/learn/cluster_metrics.h"
#include "cohandle/learn/seed_clusters.h"
#include "cohandle/learn/surface_truth.h"
#include "cohandle/pipeline/run_pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/abstractor.h"
#include "cohandle/stages/clusterer.h"
#include "cohandle/stages/segmenter.h"

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

struct Row {
  std::string family;
  int models = 0;
  std::string plugin;
  std::size_t surfaces = 0;
  int seeds = 0;
  int clusters = 0;
  double accuracy = 0;
  double ari = 0;
  double prepare_s = 0;
  double cluster_s = 0;
};

int usage(const char* why) {
  std::fprintf(stderr, "clustering_bench: %s\nusage: clustering_bench [--max-models N] [--threads T]\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int max_models = 100;
  int threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--max-models" || arg == "--threads") && i + 1 < argc) {
      char* end = nullptr;
      const long value = std::strtol(argv[++i], &end, 10);
      if (*end != '\0') return usage("expected an integer");
      (arg == "--max-models" ? max_models : threads) = static_cast<int>(value);
    } else {
      return usage(("unknown argument '" + arg + "'").c_str());
    }
  }
  threads = cohandle::resolve_threads(threads);

  cohandle::PluginHost::Options host_options;
  host_options.search_path = cohandle::plugin_search_path({});
  cohandle::PluginHost host(host_options);
  auto segmenter =
      std::dynamic_pointer_cast<cohandle::Segmenter>(host.create(cohandle::StageKind::Segment, "given-labels", {}));
  auto abstractor = std::dynamic_pointer_cast<cohandle::Abstractor>(
      host.create(cohandle::StageKind::Abstract, "primitive-fit", {{"coverage", 0.9}}));
  // Each installed clusterer with its defaults, and variants that ask where the figures come
  // from: mean-shift with a smaller bandwidth (fewer merges), gmm with full covariances (closer
  // to a "compute-intensive" GMM) and with the order fixed to the number of ground-truth surfaces
  // present (an oracle: BIC stops at max_components = 10).
  struct Variant {
    std::string label, plugin;
    nlohmann::json params;
    bool oracle_order = false;
  };
  std::vector<Variant> variants;
  for (const char* name : {"constrained-mean-shift", "gmm", "hausdorff-mean-shift"}) {
    if (host.find_plugin(cohandle::StageKind::Cluster, name) == nullptr) {
      std::printf("# clusterer '%s' is not installed: skipped\n", name);
      continue;
    }
    variants.push_back({name, name, nlohmann::json::object()});
    if (std::string(name) == "constrained-mean-shift") {
      variants.push_back({"constrained-mean-shift-h0.03", name, {{"bandwidth", 0.03}}});
    }
    if (std::string(name) == "gmm") {
      variants.push_back({"gmm-full", name, {{"covariance", "full"}}});
      variants.push_back({"gmm-truth-order", name, nlohmann::json::object(), true});
    }
  }

  std::vector<Row> rows;
  for (const char* family : {"cars", "airplanes"}) {
    for (int models : {5, 10, 20, 50, 100}) {
      if (models > max_models) continue;
      cohandle::CollectionSpec spec;
      spec.generate = family;
      spec.count = models;
      spec.seed = 1;
      cohandle::Collection collection = cohandle::load_collection(spec, threads, true);
      cohandle::StageContext context;
      context.threads = threads;
      context.seed = 1;
      cohandle::Segmentation segmentation = segmenter->segment(collection, context);
      std::vector<cohandle::Abstraction> abstractions(collection.shapes.size());
      cohandle::StageContext shape_context;
      shape_context.seed = 1;
      cohandle::parallel_for(collection.shapes.size(), threads, [&](std::size_t i) {
        abstractions[i] = abstractor->abstract(collection.shapes[i], segmentation.shapes[i],
                                               segmentation.segment_names, shape_context);
      });
      auto t0 = Clock::now();
      cohandle::ClusteringInput input =
          cohandle::prepare_clustering(collection, segmentation, abstractions, cohandle::SeedOptions{}, threads);
      const double prepare_s = seconds(t0);
      // The classes results.json scores cluster.accuracy against (docs/clustering.md, "Ground truth").
      const std::vector<int> truth = cohandle::surface_truth_classes(collection, abstractions, input.surfaces);

      std::set<int> truth_present(truth.begin(), truth.end());
      truth_present.erase(-1);
      for (const Variant& variant : variants) {
        nlohmann::json params = variant.params;
        if (variant.oracle_order) params["components"] = static_cast<int>(truth_present.size());
        const std::string& plugin = variant.label;
        auto clusterer = std::dynamic_pointer_cast<cohandle::Clusterer>(
            host.create(cohandle::StageKind::Cluster, variant.plugin, params));
        auto t1 = Clock::now();
        cohandle::Clustering clustering = clusterer->cluster(input, context);
        const double cluster_s = seconds(t1);
        std::vector<int> predicted_known, truth_known;
        for (std::size_t k = 0; k < truth.size(); ++k) {
          if (truth[k] < 0) continue;
          predicted_known.push_back(clustering.cluster[k]);
          truth_known.push_back(truth[k]);
        }
        rows.push_back({family, models, plugin, input.surfaces.size(), input.seed_count, clustering.cluster_count,
                        cohandle::clustering_accuracy(predicted_known, truth_known),
                        cohandle::adjusted_rand_index(predicted_known, truth_known), prepare_s, cluster_s});
        const Row& r = rows.back();
        std::fprintf(stderr, "%s %d %s: %.3f s\n", family, models, plugin.c_str(), r.cluster_s);
      }
    }
  }

  std::printf("%-10s %6s %-28s %8s %6s %8s %8s %8s %10s %10s\n", "family", "models", "plugin", "surfaces", "seeds",
              "clusters", "accuracy", "ARI", "prepare s", "seconds");
  for (const Row& r : rows) {
    std::printf("%-10s %6d %-28s %8zu %6d %8d %8.4f %8.4f %10.3f %10.3f\n", r.family.c_str(), r.models,
                r.plugin.c_str(), r.surfaces, r.seeds, r.clusters, r.accuracy, r.ari, r.prepare_s, r.cluster_s);
  }
  // Per family, then the mean over the families of each (plugin, models) point.
  std::map<std::pair<std::string, int>, std::vector<const Row*>> by_point;
  for (const Row& r : rows) {
    const std::string key = "cluster." + r.plugin + "." + r.family + "." + std::to_string(r.models);
    std::printf("%s.accuracy=%.6f\n%s.ari=%.6f\n%s.seconds=%.6f\n", key.c_str(), r.accuracy, key.c_str(), r.ari,
                key.c_str(), r.cluster_s);
    by_point[{r.plugin, r.models}].push_back(&r);
  }
  for (const auto& [point, members] : by_point) {
    double accuracy = 0, time = 0;
    for (const Row* r : members) {
      accuracy += r->accuracy;
      time += r->cluster_s;
    }
    const double n = static_cast<double>(members.size());
    const std::string key = "cluster." + point.first + "." + std::to_string(point.second);
    std::printf("%s.accuracy=%.6f\n%s.seconds=%.6f\n", key.c_str(), accuracy / n, key.c_str(), time / n);
  }
  return 0;
}
