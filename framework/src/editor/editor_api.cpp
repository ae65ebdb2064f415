#include "cohandle/editor/editor_api.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <tuple>
#include <vector>

#include <stdlib.h>
#include <unistd.h>

#include <openssl/rand.h>

#include "cohandle/editor/editor_session.h"
#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/resolve_edits.h"
#include "cohandle/propagate/soft_constraints.h"
#include "cohandle/report/mesh_payload.h"

namespace fs = std::filesystem;

namespace cohandle {

struct EditorApi::Session {
  std::mutex lock;  // one request of this session at a time
  std::unique_ptr<EditorSession> editor;
  double tokens = 0.0;
  double last_refill = 0.0;
  double last_used = 0.0;
};

namespace {

using Clock = std::chrono::steady_clock;

// A client's mistake: a 4xx answer, nothing changed.
struct ClientError {
  int status;
  std::string message;
};

[[noreturn]] void fail(int status, const std::string& message) { throw ClientError{status, message}; }

ApiResponse json_response(int status, const nlohmann::json& body) {
  ApiResponse r;
  r.status = status;
  r.body = body.dump();
  return r;
}

ApiResponse error_response(int status, const std::string& message) {
  return json_response(status, {{"error", {{"status", status}, {"message", message}}}});
}

nlohmann::json parse_body(const std::string& body) {
  nlohmann::json j = nlohmann::json::parse(body, nullptr, false);
  if (j.is_discarded()) fail(400, "the request body is not JSON");
  if (!j.is_object()) fail(400, "the request body must be a JSON object");
  return j;
}

int int_field(const nlohmann::json& j, const std::string& key) {
  auto it = j.find(key);
  if (it == j.end()) fail(400, "missing field '" + key + "'");
  if (!it->is_number_integer()) fail(400, "field '" + key + "' must be an integer");
  const auto value = it->get<long long>();
  if (value < -1000000000LL || value > 1000000000LL) fail(400, "field '" + key + "' is out of range");
  return static_cast<int>(value);
}

std::string string_field(const nlohmann::json& j, const std::string& key) {
  auto it = j.find(key);
  if (it == j.end()) fail(400, "missing field '" + key + "'");
  if (!it->is_string()) fail(400, "field '" + key + "' must be a string");
  return it->get<std::string>();
}

std::string random_token() {
  unsigned char bytes[16];
  if (RAND_bytes(bytes, sizeof bytes) != 1) throw Error("the system's random source failed");
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char b : bytes) {
    out += hex[b >> 4];
    out += hex[b & 15];
  }
  return out;
}

std::string positions_base64(const MatrixX3d& V) {
  std::vector<float> data(static_cast<std::size_t>(V.rows()) * 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    for (int c = 0; c < 3; ++c) data[static_cast<std::size_t>(3 * i + c)] = static_cast<float>(V(i, c));
  }
  return base64_encode(data.data(), data.size() * sizeof(float));
}

nlohmann::json violation_json(const SoftConstraintViolation& v) {
  return {{"label", v.label},     {"z", v.z},
          {"value", v.value},     {"expected", v.expected},
          {"dependent_handle", v.dependent_handle}, {"dependent_dof", to_string(v.dependent_dof)},
          {"source_handle", v.source_handle},       {"source_dof", to_string(v.source_dof)},
          {"untouched", v.untouched}};
}

// The state of a session as the page draws it.
nlohmann::json update_json(const EditorSession& session, const EditorModel& model) {
  const EditorUpdate& u = session.current();
  nlohmann::json handles = nlohmann::json::array();
  for (const PlannedHandle& h : u.plan.handles) {
    if (h.role == HandleRole::Untouched) continue;
    handles.push_back({{"handle", h.handle}, {"name", h.name}, {"role", to_string(h.role)}, {"values", h.values},
                       {"before", h.before}, {"reason", h.reason}});
  }
  nlohmann::json targets = nlohmann::json::array();
  for (const SurfaceTarget& t : u.request.targets) {
    std::vector<double> m(u.request.targets.empty() ? 0 : 16);
    const Eigen::Matrix4d matrix = t.transform.matrix();
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) m[static_cast<std::size_t>(4 * c + r)] = matrix(r, c);  // column-major, as three.js reads it
    }
    targets.push_back({{"segment_index", t.segment_index}, {"surface", t.surface}, {"role", to_string(t.role)}, {"matrix", m}});
  }
  std::vector<SoftConstraintViolation> violations = u.plan.violations_after;
  if (session.values().empty()) {
    // No edit: the gauges show what the model itself violates.
    const HandleConfiguration configuration = handle_configuration(model.analysis.model, session.shape());
    const PropagationOptions& o = model.propagation;
    violations = soft_constraint_violations(model.analysis.model, configuration, o.soft_sigmas, o.min_sigma);
  }
  nlohmann::json gauges = nlohmann::json::array();
  for (const SoftConstraintViolation& v : violations) gauges.push_back(violation_json(v));
  nlohmann::json values = nlohmann::json::array();
  for (const EditedHandle& e : session.values()) {
    nlohmann::json dofs = nlohmann::json::object();
    for (const auto& [dof, value] : e.values) dofs[to_string(dof)] = value;
    values.push_back({{"handle", e.handle}, {"values", dofs}});
  }
  nlohmann::json user_values = nlohmann::json::array();
  for (const ResolvedDofValue& v : u.plan.user_values) {
    user_values.push_back({{"handle", v.handle}, {"dof", to_string(v.dof)}, {"value", v.value}, {"before", v.before},
                           {"beyond_range", v.beyond_range}});
  }
  return {{"shape", session.shape()},
          {"vertices", u.V.rows()},
          {"positions", positions_base64(u.V)},
          {"seconds", {{"propagate", u.propagate_seconds}, {"deform", u.deform_seconds}, {"total", u.total_seconds}}},
          {"handles", handles},
          {"targets", targets},
          {"violations", gauges},
          {"soft_sigmas", model.propagation.soft_sigmas},
          {"values", values},
          {"user_values", user_values},
          {"notes", u.plan.notes},
          {"converged", session.values().empty() ? true : u.plan.converged},
          {"constraints", to_string(session.constraints())},
          {"can_undo", session.can_undo()},
          {"can_redo", session.can_redo()}};
}

std::map<Dof, double> dof_values(const nlohmann::json& j) {
  auto it = j.find("values");
  if (it == j.end()) fail(400, "missing field 'values' (an object of DOF name -> number, e.g. {\"r\": 0.12})");
  if (!it->is_object()) fail(400, "field 'values' must be an object of DOF name -> number");
  if (it->empty()) fail(400, "field 'values' is empty");
  if (it->size() > static_cast<std::size_t>(kDofCount)) fail(400, "field 'values' has more entries than there are DOFs");
  std::map<Dof, double> out;
  for (const auto& [name, value] : it->items()) {
    Dof dof;
    try {
      dof = dof_from_string(name);
    } catch (const InputError&) {
      fail(400, "'" + name + "' is not a DOF (tx ty tz rx ry rz sx sy sz r l)");
    }
    if (!value.is_number()) fail(400, "the value of '" + name + "' must be a number");
    const double v = value.get<double>();
    // A bound far beyond any DOF of a unit-diagonal model (lengths) or an angle in degrees.
    if (!std::isfinite(v) || std::abs(v) > 1e6) fail(400, "the value of '" + name + "' must be finite and within ±1e6");
    out[dof] = v;
  }
  return out;
}

// A mesh written by the project's own writers into a folder of our own, read back as bytes.
std::string mesh_bytes(const Mesh& mesh, const std::string& extension) {
  std::string pattern = (fs::temp_directory_path() / "cohandle-export-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) throw Error("cannot make a temporary folder for the export");
  const fs::path folder = pattern;
  const fs::path file = folder / ("model." + extension);
  std::string bytes;
  try {
    write_mesh(file.string(), mesh);
    std::ifstream in(file, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    bytes = s.str();
  } catch (...) {
    std::error_code ec;
    fs::remove_all(folder, ec);
    throw;
  }
  std::error_code ec;
  fs::remove_all(folder, ec);
  return bytes;
}

}  // namespace

bool EditorApiOptions::is_valid(std::string* why) const {
  auto bad = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (max_body_bytes < 1024) return bad("max_body_bytes is " + std::to_string(max_body_bytes) + "; it must be >= 1024");
  if (max_sessions < 1) return bad("max_sessions is " + std::to_string(max_sessions) + "; it must be >= 1");
  if (!(idle_seconds >= 0)) return bad("idle_seconds is " + std::to_string(idle_seconds) + "; it must be >= 0");
  if (!(rate_per_second > 0)) return bad("rate_per_second is " + std::to_string(rate_per_second) + "; it must be > 0");
  if (!(rate_burst >= 1)) return bad("rate_burst is " + std::to_string(rate_burst) + "; it must be >= 1");
  return true;
}

EditorApi::EditorApi(std::shared_ptr<const EditorModel> model, std::map<std::string, StaticFile> files,
                     EditorApiOptions options)
    : model_(std::move(model)), files_(std::move(files)), options_(std::move(options)) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("editor options: " + why);
  creation_tokens_ = options_.rate_burst;
  creation_time_ = now();
}

EditorApi::~EditorApi() = default;

double EditorApi::now() const {
  if (options_.clock) return options_.clock();
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

std::size_t EditorApi::session_count() const {
  std::lock_guard<std::mutex> guard(mutex_);
  return sessions_.size();
}

std::shared_ptr<EditorApi::Session> EditorApi::find_session(const std::string& token) {
  std::lock_guard<std::mutex> guard(mutex_);
  auto it = sessions_.find(token);
  if (it == sessions_.end()) fail(404, "unknown session; start one with POST /api/session");
  Session& s = *it->second;
  const double t = now();
  s.tokens = std::min(options_.rate_burst, s.tokens + (t - s.last_refill) * options_.rate_per_second);
  s.last_refill = t;
  if (s.tokens < 1.0) fail(429, "too many requests in this session; send the next one after the previous answer");
  s.tokens -= 1.0;
  s.last_used = t;
  return it->second;
}

ApiResponse EditorApi::create_session() {
  {
    std::lock_guard<std::mutex> guard(mutex_);
    const double t = now();
    creation_tokens_ = std::min(options_.rate_burst, creation_tokens_ + (t - creation_time_) * options_.rate_per_second);
    creation_time_ = t;
    if (creation_tokens_ < 1.0) fail(429, "too many new sessions; try again in a moment");
    if (static_cast<int>(sessions_.size()) >= options_.max_sessions) {
      auto oldest = std::min_element(sessions_.begin(), sessions_.end(),
                                     [](const auto& a, const auto& b) { return a.second->last_used < b.second->last_used; });
      if (t - oldest->second->last_used < options_.idle_seconds) {
        fail(503, "the editor has " + std::to_string(sessions_.size()) + " sessions in use, its limit; try again later");
      }
      sessions_.erase(oldest);
    }
    creation_tokens_ -= 1.0;
  }
  // The session's stages are made outside the lock: other clients go on meanwhile.
  auto session = std::make_shared<Session>();
  session->editor = std::make_unique<EditorSession>(model_);
  std::string token = random_token();
  {
    std::lock_guard<std::mutex> guard(mutex_);
    const double t = now();
    session->tokens = options_.rate_burst;
    session->last_refill = t;
    session->last_used = t;
    sessions_[token] = session;
  }
  nlohmann::json shapes = nlohmann::json::array();
  for (std::size_t i = 0; i < model_->shape_ids.size(); ++i) {
    shapes.push_back({{"index", static_cast<int>(i)},
                      {"id", model_->shape_ids[i]},
                      {"vertices", model_->analysis.collection.shapes[i].mesh.V.rows()}});
  }
  return json_response(200, {{"session", token},
                             {"pipeline", model_->pipeline_name},
                             {"propagate", model_->propagate_plugin},
                             {"deform", model_->deform_plugin},
                             {"constraints", to_string(model_->propagation.constraints)},
                             {"soft_sigmas", model_->propagation.soft_sigmas},
                             {"shapes", shapes}});
}

ApiResponse EditorApi::handle(const ApiRequest& request) {
  try {
    if (request.body.size() > options_.max_body_bytes) {
      return error_response(413, "the request body has " + std::to_string(request.body.size()) +
                                     " bytes; the limit is " + std::to_string(options_.max_body_bytes));
    }
    return route(request);
  } catch (const ClientError& e) {
    return error_response(e.status, e.message);
  } catch (const InputError& e) {
    // The session refused the change (a locked DOF, a value out of range, ...): nothing changed.
    return error_response(422, e.message());
  } catch (const PluginError& e) {
    return error_response(500, std::string("the ") + e.what());
  } catch (const std::exception& e) {
    return error_response(500, std::string("internal error: ") + e.what());
  }
}

ApiResponse EditorApi::route(const ApiRequest& request) {
  const std::string& path = request.path;
  if (path.rfind("/api/", 0) != 0) {
    auto file = files_.find(path);
    if (file == files_.end()) fail(404, "no page at " + path.substr(0, 200));
    if (request.method != "GET" && request.method != "HEAD") fail(405, path + " answers GET only");
    ApiResponse r;
    r.content_type = file->second.content_type;
    r.body = file->second.body;
    return r;
  }
  if (path == "/api/semantic") {
    if (request.method != "GET") fail(405, path + " answers GET only");
    // Each parameter's handle (a name or a glob) as the indices of the handles it names, so
    // that the page needs no glob matching of its own.
    nlohmann::json parameters = nlohmann::json::array();
    for (const nlohmann::json& p : model_->semantic) {
      nlohmann::json entry = p;
      std::vector<int> handles;
      try {
        handles = match_handles(model_->analysis.model, p.value("handle", std::string()), "semantic");
      } catch (const InputError&) {
        // A parameter whose handle the model did not learn has no handles: the page shows none.
      }
      entry["handles"] = handles;
      parameters.push_back(std::move(entry));
    }
    return json_response(200, {{"parameters", parameters}});
  }
  static const std::vector<std::string> posts = {"/api/session", "/api/open",  "/api/edit",     "/api/undo",  "/api/redo",
                                                 "/api/state",   "/api/reset", "/api/constraints", "/api/codeform",
                                                 "/api/export"};
  if (std::find(posts.begin(), posts.end(), path) == posts.end()) fail(404, "no API call " + path.substr(0, 200));
  if (request.method != "POST") fail(405, path + " answers POST only (a JSON body)");
  if (path == "/api/session") return create_session();

  const nlohmann::json body = parse_body(request.body);
  std::shared_ptr<Session> session = find_session(string_field(body, "session"));
  std::lock_guard<std::mutex> guard(session->lock);
  EditorSession& editor = *session->editor;
  const auto start = Clock::now();
  auto answer = [&](nlohmann::json j) {
    j["seconds"]["server"] = std::chrono::duration<double>(Clock::now() - start).count();
    return json_response(200, j);
  };

  if (path == "/api/open") {
    editor.open(int_field(body, "shape"));
    nlohmann::json j = update_json(editor, *model_);
    j["model"] = editor.describe();
    return answer(std::move(j));
  }
  if (editor.shape() < 0) fail(409, "no model is open in this session; POST /api/open first");
  if (path == "/api/edit") {
    const int handle = int_field(body, "handle");
    const std::map<Dof, double> values = dof_values(body);
    bool new_step = true;
    if (auto it = body.find("new_step"); it != body.end()) {
      if (!it->is_boolean()) fail(400, "field 'new_step' must be true or false");
      new_step = it->get<bool>();
    }
    editor.set_values(handle, values, new_step);
    return answer(update_json(editor, *model_));
  }
  if (path == "/api/undo" || path == "/api/redo") {
    const bool done = path == "/api/undo" ? editor.undo() : editor.redo();
    if (!done) fail(409, std::string("nothing to ") + (path == "/api/undo" ? "undo" : "redo"));
    return answer(update_json(editor, *model_));
  }
  if (path == "/api/state") return answer(update_json(editor, *model_));
  if (path == "/api/reset") {
    editor.open(editor.shape());
    return answer(update_json(editor, *model_));
  }
  if (path == "/api/constraints") {
    const std::string mode = string_field(body, "mode");
    if (mode != "off" && mode != "on" && mode != "ranges") fail(400, "mode must be off, on or ranges");
    editor.set_constraints(constraints_mode_from_string(mode));
    return answer(update_json(editor, *model_));
  }
  if (path == "/api/codeform") {
    nlohmann::json models = nlohmann::json::array();
    for (const CoDeformation& co : editor.co_deform()) {
      const Shape& s = model_->analysis.collection.shapes[static_cast<std::size_t>(co.shape)];
      Mesh mesh;
      mesh.V = co.V;
      mesh.F = s.mesh.F;
      // Thumbnails: large models are decimated for the page (report/mesh_payload.h).
      models.push_back({{"shape", co.shape},
                        {"id", s.id},
                        {"deformed", co.deformed},
                        {"notes", co.notes},
                        {"mesh", mesh_payload(mesh, cluster_vertices(mesh, 20000))}});
    }
    return answer({{"models", models}});
  }
  // /api/export
  const std::string format = string_field(body, "format");
  if (format != "obj" && format != "glb") fail(400, "format must be obj or glb");
  ApiResponse r;
  r.body = mesh_bytes(editor.deformed_mesh(), format);
  r.content_type = format == "obj" ? "model/obj" : "model/gltf-binary";
  r.filename = model_->shape_ids[static_cast<std::size_t>(editor.shape())] + "-edited." + format;
  return r;
}

std::map<std::string, StaticFile> editor_page_files(const std::string& bundle_dir) {
  const std::vector<std::tuple<std::string, std::string, std::string>> files = {
      {"/", "editor.html", "text/html; charset=utf-8"},
      {"/cohandle-editor.js", "cohandle-editor.js", "text/javascript; charset=utf-8"},
      {"/cohandle-editor.css", "cohandle-editor.css", "text/css; charset=utf-8"}};
  std::map<std::string, StaticFile> out;
  for (const auto& [url, name, type] : files) {
    const fs::path file = fs::path(bundle_dir) / name;
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      throw InputError("the editor page's file " + name + " is missing from the bundle folder; build the web bundle "
                       "(ninja -C build cohandle_web, needs node and npm)",
                       {file.string()});
    }
    std::ostringstream s;
    s << in.rdbuf();
    out[url] = {type, s.str()};
  }
  return out;
}

}  // namespace cohandle
