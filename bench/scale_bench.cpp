// Scale of the analysis with the number of models: generated cars (100, 300 and 1,000 by
// default, or the counts given as arguments) through segment (given-labels), abstract
// (primitive-fit), seeds, features, cluster (constrained-mean-shift) and learn, with the
// pipeline's default settings on all cores. Each count runs in a child process of its own so that
// its peak memory is its own; within it the peak resident set (VmHWM) is reset before each stage
// (/proc/self/clear_refs), so a stage's peak is the most memory the process held during it.
// Prints a table, then scale.seconds.<models>[.<stage>]=, scale.peak_mb.<models>[.<stage>]= and
// scale.exponent= (the log-log slope of the total seconds from the smallest count to the largest;
// also per stage, and scale.exponent.peak_mb for memory). `--partners=all|nearest|auto` sets
// SeedOptions::partners (default auto), `--basins=false|true` the constrained-mean-shift
// parameter `basins` (default true), `--starts-per-group=K` its `starts_per_group` (default 100;
// 0: every surface starts); the accuracy of the clusters against the generator's truth
// (cluster.accuracy of docs/clustering.md) is printed with the counts, outside the timings.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cohandle/core/parallel.h"
#include "cohandle/learn/cluster_metrics.h"
#include "cohandle/learn/learn_handles.h"
#include "cohandle/learn/seed_clusters.h"
#include "cohandle/learn/surface_truth.h"
#include "cohandle/pipeline/run_pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/abstractor.h"
#include "cohandle/stages/clusterer.h"
#include "cohandle/stages/segmenter.h"

namespace {

const std::vector<std::string> kStages = {"load", "segment", "abstract", "seeds", "features", "cluster", "learn"};

double seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The process's peak resident set since the last reset, in MB (VmHWM of /proc/self/status).
double peak_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  }
  return 0.0;
}

// Resets VmHWM to the current resident set (Linux >= 4.0).
void reset_peak() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
}

// Options given on the command line, passed on to each child.
struct BenchOptions {
  cohandle::SeedOptions seeds;
  nlohmann::json cluster_params = nlohmann::json::object();  // constrained-mean-shift params
  std::string arguments;  // as given, for the children
};

// One count in this process: prints "stage seconds peak_mb" lines on stdout.
int run_one(int models, const BenchOptions& options) {
  const int threads = cohandle::resolve_threads(0);
  cohandle::PluginHost::Options host_options;
  host_options.search_path = cohandle::plugin_search_path({});
  cohandle::PluginHost host(host_options);
  auto segmenter = std::dynamic_pointer_cast<cohandle::Segmenter>(
      host.create(cohandle::StageKind::Segment, "given-labels", nullptr));
  auto abstractor = std::dynamic_pointer_cast<cohandle::Abstractor>(host.create(cohandle::StageKind::Abstract, "primitive-fit", nullptr));
  auto clusterer = std::dynamic_pointer_cast<cohandle::Clusterer>(
      host.create(cohandle::StageKind::Cluster, "constrained-mean-shift", options.cluster_params));
  cohandle::StageContext context;
  context.threads = threads;
  context.seed = 1;
  auto stage = [&](const char* name, auto&& fn) {
    reset_peak();
    const auto t = std::chrono::steady_clock::now();
    fn();
    std::printf("%s %.6f %.3f\n", name, seconds(t), peak_mb());
    std::fflush(stdout);
  };

  cohandle::CollectionSpec spec;
  spec.generate = "cars";
  spec.count = models;
  spec.seed = 1;
  cohandle::Collection collection;
  stage("load", [&] { collection = cohandle::load_collection(spec, threads, true); });
  cohandle::Segmentation segmentation;
  stage("segment", [&] { segmentation = segmenter->segment(collection, context); });
  std::vector<cohandle::Abstraction> abstractions(collection.shapes.size());
  stage("abstract", [&] {
    cohandle::StageContext one = context;
    one.threads = 1;
    cohandle::parallel_for(collection.shapes.size(), threads, [&](std::size_t i) {
      abstractions[i] = abstractor->abstract(collection.shapes[i], segmentation.shapes[i], segmentation.segment_names, one);
    });
  });
  // prepare_clustering in its two steps: the seeds (Eq. 1 between corresponding surfaces), then
  // the features, whose per-surface part (samples, PCA, normal, curvature histogram) is per shape.
  cohandle::ClusteringInput input;
  input.collection = &collection;
  input.segmentation = &segmentation;
  input.abstractions = &abstractions;
  stage("seeds", [&] {
    input.surfaces = cohandle::list_surfaces(abstractions);
    input.seed = cohandle::seed_clusters(abstractions, input.surfaces, options.seeds, threads, &input.seed_count);
  });
  stage("features", [&] {
    input.features =
        cohandle::surface_features(abstractions, input.surfaces, input.seed, input.seed_count, options.seeds, threads);
  });
  cohandle::Clustering clustering;
  stage("cluster", [&] {
    clustering = clusterer->cluster(input, context);
    clustering.surfaces = input.surfaces;
  });
  stage("learn", [&] {
    const cohandle::LearnResult learned = cohandle::learn_handle_model(collection, segmentation, abstractions, clustering,
                                                                       cohandle::LearnOptions(), threads);
    if (learned.model.handles.empty()) std::fprintf(stderr, "no handles learned\n");
  });
  const std::vector<int> truth = cohandle::surface_truth_classes(collection, abstractions, clustering.surfaces);
  std::vector<int> predicted_known, truth_known;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    if (truth[k] < 0) continue;
    predicted_known.push_back(clustering.cluster[k]);
    truth_known.push_back(truth[k]);
  }
  std::fprintf(stderr, "\n%d models: %zu surfaces, %d seeds, %d clusters, cluster.accuracy %.4f (partners %s)\n", models,
               input.surfaces.size(), input.seed_count, clustering.cluster_count,
               cohandle::clustering_accuracy(predicted_known, truth_known), cohandle::to_string(options.seeds.partners).c_str());
  return 0;
}

struct Measured {
  std::map<std::string, double> seconds, peak_mb;
  double total_seconds = 0.0, total_peak_mb = 0.0;
};

// Runs `self --one models` and reads its lines.
bool measure(const char* self, int models, const BenchOptions& options, Measured* out) {
  const std::string command = std::string(self) + options.arguments + " --one " + std::to_string(models);
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return false;
  char name[64];
  double s = 0.0, mb = 0.0;
  while (std::fscanf(pipe, "%63s %lf %lf", name, &s, &mb) == 3) {
    std::fprintf(stderr, "  %d models, %s: %.2f s, peak %.1f MB\n", models, name, s, mb);
    out->seconds[name] = s;
    out->peak_mb[name] = mb;
    out->total_seconds += s;
    out->total_peak_mb = std::max(out->total_peak_mb, mb);
  }
  const int status = pclose(pipe);
  return status == 0 && out->seconds.size() == kStages.size();
}

double slope(double small, double large, int n_small, int n_large) {
  if (!(small > 0.0) || !(large > 0.0) || n_small == n_large) return 0.0;
  return std::log(large / small) / std::log(static_cast<double>(n_large) / n_small);
}

}  // namespace

int main(int argc, char** argv) {
  BenchOptions options;
  std::vector<int> counts;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--partners=", 0) == 0) {
      options.seeds.partners = cohandle::seed_partners_from_string(arg.substr(11));
      options.arguments += " " + arg;
    } else if (arg == "--basins=false" || arg == "--basins=true") {
      options.cluster_params["basins"] = arg == "--basins=true";
      options.arguments += " " + arg;
    } else if (arg.rfind("--starts-per-group=", 0) == 0) {
      options.cluster_params["starts_per_group"] = std::atoi(arg.substr(19).c_str());
      options.arguments += " " + arg;
    } else if (arg == "--one" && i + 1 < argc) {
      return run_one(std::atoi(argv[i + 1]), options);
    } else {
      counts.push_back(std::atoi(argv[i]));
    }
  }
  if (counts.empty()) counts = {100, 300, 1000};
  std::vector<Measured> rows;
  for (int n : counts) {
    Measured m;
    if (!measure(argv[0], n, options, &m)) {
      std::fprintf(stderr, "the run of %d models failed\n", n);
      return 1;
    }
    // Each count as it is measured, so that a long run shows its progress.
    std::fprintf(stderr, "measured %d models: %.2f s, peak %.1f MB\n", n, m.total_seconds, m.total_peak_mb);
    rows.push_back(m);
  }
  std::printf("%-8s", "models");
  for (const std::string& s : kStages) std::printf(" %10s", (s + " s").c_str());
  std::printf(" %10s %10s\n", "total s", "peak MB");
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::printf("%-8d", counts[r]);
    for (const std::string& s : kStages) std::printf(" %10.2f", rows[r].seconds.at(s));
    std::printf(" %10.2f %10.1f\n", rows[r].total_seconds, rows[r].total_peak_mb);
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string n = std::to_string(counts[r]);
    std::printf("scale.seconds.%s=%.6f\nscale.peak_mb.%s=%.3f\n", n.c_str(), rows[r].total_seconds, n.c_str(),
                rows[r].total_peak_mb);
    for (const std::string& s : kStages) {
      std::printf("scale.seconds.%s.%s=%.6f\nscale.peak_mb.%s.%s=%.3f\n", n.c_str(), s.c_str(), rows[r].seconds.at(s),
                  n.c_str(), s.c_str(), rows[r].peak_mb.at(s));
    }
  }
  const Measured& a = rows.front();
  const Measured& b = rows.back();
  const int na = counts.front(), nb = counts.back();
  std::printf("scale.exponent=%.3f\n", slope(a.total_seconds, b.total_seconds, na, nb));
  std::printf("scale.exponent.peak_mb=%.3f\n", slope(a.total_peak_mb, b.total_peak_mb, na, nb));
  for (const std::string& s : kStages) {
    std::printf("scale.exponent.%s=%.3f\n", s.c_str(), slope(a.seconds.at(s), b.seconds.at(s), na, nb));
  }
  return 0;
}
