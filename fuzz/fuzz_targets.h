#pragma once
// The bodies of the fuzz targets, one function per parser of outside input. Each takes the bytes
// of one input and feeds them to the parser the way the command would (through a file, as the
// command reads files). A parser may reject the input only with the error the command reports to
// the user (cohandle::InputError, and for JSON nlohmann's parse and type errors, which the stage
// cache reports as a corrupt entry); any other exception, a crash, a hang or a sanitizer report is
// a finding. Used by the libFuzzer executables in fuzz/ (scripts/fuzz) and by the regression test
// that replays the seed corpora and the minimised reproducers (tests/fuzz).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cohandle/editor/editor_api.h"
#include "cohandle/editor/editor_model.h"
#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/model/abstraction.h"
#include "cohandle/model/clustering.h"
#include "cohandle/model/deform_result.h"
#include "cohandle/model/edit.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/sweep/sweep.h"

namespace cohandle::fuzz {

/// A private scratch folder of this process, made once, where inputs are written as files.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = std::filesystem::temp_directory_path() / ("cohandle-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = (scratch() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// A finding: the parser failed in a way the command would not report as bad input.
[[noreturn]] inline void finding(const char* what) {
  std::fprintf(stderr, "finding: %s\n", what);
  std::abort();
}

/// One mesh file with extension `extension` (".obj", ".off", ".ply", ".stl", ".gltf", ".glb").
inline void mesh(const std::string& extension, const std::uint8_t* data, std::size_t size) {
  const std::string path = write_input("input" + extension, data, size);
  try {
    const Mesh m = read_mesh(path);
    // What a reader returns must be usable as it is: indices in range, finite positions.
    for (Eigen::Index i = 0; i < m.F.size(); ++i) {
      if (m.F.data()[i] < 0 || m.F.data()[i] >= m.V.rows()) finding("a face index out of range was returned");
    }
    if (!m.V.allFinite()) finding("a non-finite vertex was returned");
    if (!m.labels.empty() && m.labels.size() != static_cast<std::size_t>(m.F.rows())) {
      finding("labels and faces differ in number");
    }
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    finding("a mesh reader threw something other than InputError");
  }
}

/// A `.labels` file; the first byte is the face count it must match.
inline void labels(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const std::string path = write_input("input.labels", data + 1, size - 1);
  try {
    const std::vector<std::string> l = read_labels(path, data[0]);
    if (l.size() != data[0]) finding("read_labels returned another count than asked for");
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    finding("read_labels threw something other than InputError");
  }
}

/// The build's plugins, scanned once per process (pipelines are validated against their schemas).
inline PluginHost& host(const std::string& plugin_dir) {
  static std::unique_ptr<PluginHost> h;
  if (!h) {
    PluginHost::Options o;
    o.search_path = {plugin_dir};
    h = std::make_unique<PluginHost>(o);
  }
  return *h;
}

/// A pipeline file, validated as `cohandle validate` does.
inline void pipeline(const std::string& plugin_dir, const std::uint8_t* data, std::size_t size) {
  const PluginHost& plugins = host(plugin_dir);
  const std::string path = write_input("pipeline.yaml", data, size);
  try {
    load_pipeline(path, {}, plugins);
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    finding("load_pipeline threw something other than InputError");
  }
}

/// A sweep file, beside a valid pipeline `p.yaml` it may name, validated as `cohandle sweep
/// --dry-run` does.
inline void sweep(const std::string& plugin_dir, const std::uint8_t* data, std::size_t size) {
  const PluginHost& plugins = host(plugin_dir);
  static const bool pipeline_written = [] {
    std::ofstream((scratch() / "p.yaml").string())
        << "version: 1\nname: p\ncollection: { generate: cars, count: 3 }\nstages:\n  segment: { plugin: given-labels }\n";
    return true;
  }();
  (void)pipeline_written;
  const std::string path = write_input("sweep.yaml", data, size);
  try {
    load_sweep(path, plugins);
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    finding("load_sweep threw something other than InputError");
  }
}

template <class T>
void model_json_as(const nlohmann::json& j) {
  T value = j.get<T>();
  // A value read must write back and read again to the same text (what the cache relies on).
  const std::string once = nlohmann::json(value).dump();
  const std::string twice = nlohmann::json(nlohmann::json::parse(once).get<T>()).dump();
  if (once != twice) finding("a model value does not survive a JSON round trip");
}

/// The JSON of a stored stage result; the first byte chooses the type.
inline void model_json(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    switch (data[0] % 6) {
      case 0: model_json_as<Segmentation>(j); break;
      case 1: model_json_as<Abstraction>(j); break;
      case 2: model_json_as<Clustering>(j); break;
      case 3: model_json_as<HandleModel>(j); break;
      case 4: model_json_as<EditPlan>(j); break;
      default: model_json_as<DeformResult>(j); break;
    }
  } catch (const nlohmann::json::exception&) {
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    finding("reading a model value from JSON threw something other than a JSON or input error");
  }
}

/// The editor's API (EditorApi::handle, what `cohandle serve` answers over HTTP) on a small
/// learned collection made once per process. The first byte chooses the call, the second the
/// method and whether the body gets the open session's token; the rest is the body. Findings:
/// handle() throwing, an answer outside 200-599, an /api/ answer that is not JSON, a 5xx answer
/// (no request may make the server fail), and a refused request (4xx) that changed the
/// session's model or values.
inline void editor_api(const std::string& plugin_dir, const std::uint8_t* data, std::size_t size) {
  struct Setup {
    std::unique_ptr<EditorApi> api;
    std::string token;
  };
  static Setup setup = [&] {
    const std::filesystem::path file = scratch() / "editor.yaml";
    std::ofstream(file.string()) << "version: 1\nname: fuzz-editor\nseed: 1\n"
                                    "collection: { generate: cars, count: 3, seed: 1, density: 0.5 }\n"
                                    "stages:\n  segment: { plugin: given-labels }\n  abstract: { plugin: primitive-fit }\n"
                                    "  cluster: { plugin: constrained-mean-shift }\n  propagate: { plugin: lp }\n"
                                    "  deform: { plugin: influence }\noutput: { segments: false }\n";
    PluginHost& plugins = host(plugin_dir);
    const Pipeline pipeline = load_pipeline(file.string(), {}, plugins);
    EditorModelOptions model_options;
    model_options.quiet = true;
    model_options.threads = 1;
    EditorApiOptions options;
    options.max_sessions = 4;
    options.idle_seconds = 0;
    options.rate_per_second = 1e12;  // the fuzzer is faster than any client
    options.rate_burst = 1e12;
    options.clock = [] { return 0.0; };
    Setup s;
    s.api = std::make_unique<EditorApi>(make_editor_model(pipeline, plugins, model_options),
                                        std::map<std::string, StaticFile>{{"/", {"text/html", "<html></html>"}}}, options);
    const ApiResponse created = s.api->handle({"POST", "/api/session", ""});
    s.token = nlohmann::json::parse(created.body).at("session").get<std::string>();
    s.api->handle({"POST", "/api/open", nlohmann::json{{"session", s.token}, {"shape", 0}}.dump()});
    return s;
  }();
  if (size < 2) return;
  static const std::vector<std::string> paths = {"/api/edit",        "/api/undo",   "/api/redo",    "/api/state",
                                                 "/api/reset",       "/api/open",   "/api/constraints", "/api/codeform",
                                                 "/api/export",      "/api/semantic", "/api/session", "/",
                                                 "/api/nothing",     "/../etc/passwd"};
  const std::string path = paths[data[0] % paths.size()];
  const std::string method = (data[1] & 1) != 0 ? "GET" : "POST";
  std::string body(reinterpret_cast<const char*>(data) + 2, size - 2);
  if ((data[1] & 2) != 0) {
    // Put the open session's token in, so that the call reaches the session.
    try {
      nlohmann::json j = nlohmann::json::parse(body);
      if (j.is_object()) {
        j["session"] = setup.token;
        body = j.dump();
      }
    } catch (const nlohmann::json::exception&) {
    }
  }
  auto state = [&] {
    const ApiResponse r = setup.api->handle({"POST", "/api/state", nlohmann::json{{"session", setup.token}}.dump()});
    if (r.status != 200) return nlohmann::json();
    nlohmann::json j = nlohmann::json::parse(r.body);
    return nlohmann::json{{"shape", j.value("shape", -1)}, {"positions", j.value("positions", "")}, {"values", j["values"]}};
  };
  const nlohmann::json before = state();
  ApiResponse answer;
  try {
    answer = setup.api->handle({method, path, body});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    finding("EditorApi::handle threw");
  }
  if (answer.status < 200 || answer.status > 599) finding("an answer status outside 200-599");
  if (answer.status >= 500) {
    std::fprintf(stderr, "%d %s\n", answer.status, answer.body.c_str());
    finding("a request made the editor answer with a server error");
  }
  if (path.rfind("/api/", 0) == 0 && answer.content_type == "application/json" && !nlohmann::json::accept(answer.body)) {
    finding("an /api/ answer is not JSON");
  }
  if (answer.status >= 400 && state() != before) finding("a refused request changed the session");
}

/// Every target by name, for the fuzz executables and the regression test.
inline void run_target(const std::string& target, const std::string& plugin_dir, const std::uint8_t* data,
                       std::size_t size) {
  if (target == "labels") return labels(data, size);
  if (target == "pipeline") return pipeline(plugin_dir, data, size);
  if (target == "sweep") return sweep(plugin_dir, data, size);
  if (target == "model_json") return model_json(data, size);
  if (target == "editor_api") return editor_api(plugin_dir, data, size);
  return mesh("." + target, data, size);
}

/// The names of the targets: fuzz/<name>_fuzz, corpora in fuzz/corpus/<name>/.
inline const std::vector<std::string>& target_names() {
  static const std::vector<std::string> names = {"obj",    "off",      "ply",   "stl",       "gltf",
                                                 "glb",    "labels",   "pipeline", "sweep", "model_json", "editor_api"};
  return names;
}

}  // namespace cohandle::fuzz
