// The interactive editor's update round trip (docs/editor.md): `cohandle serve`'s API on a
// loopback HTTP connection (cpp-httplib, keep-alive), one drag of a wheel's radius in small steps
// on a generated car of about 50k vertices (density 25). Per step: the request, the propagation
// (lp), the deformer's solve, the answer with every vertex, and its arrival; the time to parse
// the answer's JSON on the client is printed on its own. The analysis is cached in
// <build>/bench-cache (docs/cache.md), so a second run starts at once.
// Usage: editor_bench [--density D] [--count N] [--steps N] [--deformer NAME ...]
// (defaults 25, 4, 40, influence arap fem; the first that succeeds gives the headline figure;
// one that fails, e.g. a factorisation the fem plugin cannot do on this collection, is reported
// and skipped).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/editor/editor_api.h"
#include "cohandle/editor/editor_model.h"
#include "cohandle/editor/editor_server.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "support/build_paths.h"

// After Eigen: httplib.h brings in <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include <httplib.h>

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

double percentile(std::vector<double> x, double p) {
  if (x.empty()) return 0.0;
  std::sort(x.begin(), x.end());
  return x[static_cast<std::size_t>(p * static_cast<double>(x.size() - 1) + 0.5)];
}

struct Figures {
  std::string deformer;
  long vertices = 0;
  double open_ms = 0, roundtrip_median = 0, roundtrip_p90 = 0, server_median = 0, propagate_median = 0,
         deform_median = 0, parse_median = 0;
  double response_bytes = 0;
};

Figures measure(const std::string& deformer, double density, int count, int steps) {
  const std::string build = COHANDLE_BINARY_DIR;
  const std::filesystem::path folder = std::filesystem::path(build) / "bench" / "editor";
  std::filesystem::create_directories(folder);
  const std::string file = (folder / ("editor-" + deformer + ".yaml")).string();
  std::ofstream(file) << "version: 1\nname: editor-bench\nseed: 1\n"
                      << "collection: { generate: cars, count: " << count << ", seed: 1, density: " << density << " }\n"
                      << "stages:\n  segment: { plugin: given-labels }\n  abstract: { plugin: primitive-fit }\n"
                      << "  cluster: { plugin: constrained-mean-shift }\n  propagate: { plugin: lp }\n"
                      << "  deform: { plugin: " << deformer << " }\noutput: { segments: false }\n";
  cohandle::PluginHost::Options host_options;
  host_options.search_path = {build + "/lib/cohandle/plugins"};
  cohandle::PluginHost host(host_options);
  const cohandle::Pipeline pipeline = cohandle::load_pipeline(file, {}, host);
  cohandle::EditorModelOptions options;
  options.quiet = true;
  options.threads = 2;  // the analysis; the drag itself runs on the request's thread
  options.cache_dir = build + "/bench-cache";
  auto model = cohandle::make_editor_model(pipeline, host, options);

  cohandle::EditorApi api(model, {});
  cohandle::EditorServerOptions server_options;
  server_options.port = 0;
  cohandle::EditorServer server(api, server_options);
  std::thread serving([&] { server.run(); });
  struct StopServer {
    cohandle::EditorServer& server;
    std::thread& thread;
    ~StopServer() {
      server.stop();
      if (thread.joinable()) thread.join();
    }
  } stop_server{server, serving};

  httplib::Client client("127.0.0.1", server.port());
  client.set_keep_alive(true);
  client.set_tcp_nodelay(true);
  client.set_read_timeout(600, 0);
  auto post = [&](const std::string& path, const nlohmann::json& body, double* ms, std::size_t* bytes, double* parse_ms) {
    const auto start = Clock::now();
    auto r = client.Post(path.c_str(), body.dump(), "application/json");
    if (ms) *ms = ms_since(start);
    if (!r || r->status != 200) throw std::runtime_error(path + " failed: " + (r ? r->body : std::string("no answer")));
    if (bytes) *bytes = r->body.size();
    const auto parse_start = Clock::now();
    nlohmann::json j = nlohmann::json::parse(r->body);
    if (parse_ms) *parse_ms = ms_since(parse_start);
    return j;
  };

  Figures f;
  f.deformer = deformer;
  const std::string session = post("/api/session", nlohmann::json::object(), nullptr, nullptr, nullptr).at("session");
  const nlohmann::json opened = post("/api/open", {{"session", session}, {"shape", 0}}, &f.open_ms, nullptr, nullptr);
  f.vertices = opened.at("vertices").get<long>();
  // The front-left wheel's radius, else the first DOF of the model that is not fixed.
  int handle = -1;
  std::string dof, handle_name;
  double v0 = 0;
  for (const auto& h : opened.at("model").at("handles")) {
    for (const auto& d : h.at("dofs")) {
      if (d.at("state") == "fixed") continue;
      const bool wheel = h.at("name") == "wheel-front-left:radial" && d.at("dof") == "r";
      if (handle < 0 || wheel) {
        handle = h.at("index");
        handle_name = h.at("name");
        dof = d.at("dof");
        v0 = d.at("value");
      }
    }
  }
  if (handle < 0) throw std::runtime_error("the model has no DOF that is not fixed");
  std::vector<double> roundtrip, server_ms, propagate, deform, parse;
  std::size_t bytes = 0;
  for (int step = 1; step <= steps; ++step) {
    // A 10 % larger radius over the drag (an offset of 0.02 for a position).
    const double value = dof == "r" || dof[0] == 's' ? v0 * (1.0 + 0.1 * step / steps) : v0 + 0.02 * step / steps;
    double ms = 0, parse_ms = 0;
    const nlohmann::json answer = post("/api/edit",
                                       {{"session", session}, {"handle", handle}, {"values", {{dof, value}}},
                                        {"new_step", step == 1}},
                                       &ms, &bytes, &parse_ms);
    roundtrip.push_back(ms);
    parse.push_back(parse_ms);
    server_ms.push_back(1000.0 * answer.at("seconds").at("server").get<double>());
    propagate.push_back(1000.0 * answer.at("seconds").at("propagate").get<double>());
    deform.push_back(1000.0 * answer.at("seconds").at("deform").get<double>());
  }
  f.roundtrip_median = percentile(roundtrip, 0.5);
  f.roundtrip_p90 = percentile(roundtrip, 0.9);
  f.server_median = percentile(server_ms, 0.5);
  f.propagate_median = percentile(propagate, 0.5);
  f.deform_median = percentile(deform, 0.5);
  f.parse_median = percentile(parse, 0.5);
  f.response_bytes = static_cast<double>(bytes);
  std::printf("%-10s %8ld %10.0f %10.1f %8.1f %9.1f %10.1f %9.1f %8.1f %9.0f  (dragging %s %s)\n", deformer.c_str(),
              f.vertices, f.open_ms, f.roundtrip_median, f.roundtrip_p90, f.server_median, f.propagate_median,
              f.deform_median, f.parse_median, f.response_bytes / 1024.0, handle_name.c_str(), dof.c_str());
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  double density = 25;
  int count = 4, steps = 40;
  std::vector<std::string> deformers;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--density" && i + 1 < argc) density = std::atof(argv[++i]);
    else if (a == "--count" && i + 1 < argc) count = std::atoi(argv[++i]);
    else if (a == "--steps" && i + 1 < argc) steps = std::atoi(argv[++i]);
    else if (a == "--deformer" && i + 1 < argc) deformers.push_back(argv[++i]);
    else {
      std::fprintf(stderr, "usage: editor_bench [--density D] [--count N] [--steps N] [--deformer NAME ...]\n");
      return 2;
    }
  }
  if (deformers.empty()) deformers = {"influence", "arap", "fem"};
  std::printf("editor round trip on loopback: generated cars, density %g, %d models; %d drag steps of one DOF\n",
              density, count, steps);
  std::printf("%-10s %8s %10s %10s %8s %9s %10s %9s %8s %9s\n", "deformer", "vertices", "open_ms", "rt_median",
              "rt_p90", "server", "propagate", "deform", "parse", "answer_kB");
  std::vector<Figures> all;
  for (const std::string& d : deformers) {
    try {
      all.push_back(measure(d, density, count, steps));
    } catch (const std::exception& e) {
      std::printf("%-10s failed: %s\n", d.c_str(), e.what());
    }
  }
  if (all.empty()) return 1;
  const Figures& head = all.front();
  std::printf("editor.vertices=%ld\n", head.vertices);
  std::printf("editor.deformer=%s\n", head.deformer.c_str());
  std::printf("editor.open_ms=%.1f\n", head.open_ms);
  std::printf("editor.roundtrip_ms_median=%.2f\n", head.roundtrip_median);
  std::printf("editor.roundtrip_ms_p90=%.2f\n", head.roundtrip_p90);
  std::printf("editor.server_ms_median=%.2f\n", head.server_median);
  std::printf("editor.propagate_ms_median=%.2f\n", head.propagate_median);
  std::printf("editor.deform_ms_median=%.2f\n", head.deform_median);
  std::printf("editor.client_parse_ms_median=%.2f\n", head.parse_median);
  for (const Figures& f : all) std::printf("editor.%s.roundtrip_ms_median=%.2f\n", f.deformer.c_str(), f.roundtrip_median);
  return 0;
}
