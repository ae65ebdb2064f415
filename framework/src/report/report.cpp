#include "cohandle/report/report.h"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/report/mesh_payload.h"
#include "cohandle/sweep/sweep_results.h"
#include "cohandle/version.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

constexpr const char* kDataId = "cohandle-report-data";
constexpr const char* kScript = "cohandle-report.js";
constexpr const char* kStyle = "cohandle-report.css";
const std::vector<std::string> kMeshFormats = {"obj", "ply", "glb"};

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read", {path.string()});
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json read_json_file(const fs::path& path) {
  nlohmann::json j = nlohmann::json::parse(read_text(path), nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError("not a JSON object; rerun the run that wrote it", {path.string()});
  return j;
}

// The mesh file `stem`.<obj|ply|glb> in `folder`, or empty.
fs::path find_mesh(const fs::path& folder, const std::string& stem) {
  std::error_code ec;
  for (const std::string& f : kMeshFormats) {
    const fs::path p = folder / (stem + "." + f);
    if (fs::is_regular_file(p, ec)) return p;
  }
  return {};
}

// The plugins a run's resolved.yaml names per stage kind ("propagate" -> "sqp"); empty without it.
nlohmann::json stage_plugins(const fs::path& run) {
  nlohmann::json out = nlohmann::json::object();
  std::error_code ec;
  const fs::path file = run / "resolved.yaml";
  if (!fs::is_regular_file(file, ec)) return out;
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    const YAML::Node stages = root["stages"];
    if (stages && stages.IsMap()) {
      for (const auto& kv : stages) {
        if (kv.second.IsMap() && kv.second["plugin"] && kv.second["plugin"].IsScalar()) {
          out[kv.first.as<std::string>()] = kv.second["plugin"].as<std::string>();
        }
      }
    }
  } catch (const YAML::Exception& e) {
    throw InputError(std::string("not valid YAML: ") + e.what(), {file.string()});
  }
  return out;
}

struct EditFolder {
  int task = 0;
  std::string shape;
  fs::path path;
};

// edits/<task>-<shape>/ folders holding an edit_plan.json, in task order.
std::vector<EditFolder> edit_folders(const fs::path& run) {
  std::vector<EditFolder> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(run / "edits", ec)) {
    const std::string name = entry.path().filename().string();
    const std::size_t dash = name.find('-');
    if (dash == 0 || dash == std::string::npos || name.find_first_not_of("0123456789") != dash) continue;
    if (!fs::is_regular_file(entry.path() / "edit_plan.json", ec)) continue;
    out.push_back({std::stoi(name.substr(0, dash)), name.substr(dash + 1), entry.path()});
  }
  std::sort(out.begin(), out.end(), [](const EditFolder& a, const EditFolder& b) { return a.task < b.task; });
  return out;
}

nlohmann::json number_or_null(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key] : nlohmann::json();
}

// One edit's plan and deformation figures (not its meshes).
nlohmann::json edit_entry(const std::string& run, const nlohmann::json& values, const nlohmann::json& plugins,
                          const fs::path& root, const EditFolder& e) {
  const nlohmann::json plan = read_json_file(e.path / "edit_plan.json");
  nlohmann::json entry = {{"run", run},
                          {"values", values},
                          {"folder", fs::relative(e.path, root).generic_string()},
                          {"task", e.task},
                          {"shape", e.shape},
                          {"kind", plan.value("kind", std::string())},
                          {"plugin", plan.value("plugin", plugins.value("propagate", std::string()))},
                          {"deformer", plugins.value("deform", std::string())},
                          {"status", plan.value("status", std::string())},
                          {"converged", plan.value("converged", false)},
                          {"message", plan.value("message", std::string())},
                          {"propagate_seconds", number_or_null(plan, "seconds")},
                          {"objective", number_or_null(plan, "objective")},
                          {"objective_before", number_or_null(plan, "objective_before")},
                          {"violations_before", plan.contains("violations_before") ? plan["violations_before"].size() : 0},
                          {"violations_after", plan.contains("violations_after") ? plan["violations_after"].size() : 0},
                          {"user_values", plan.contains("user_values") ? plan["user_values"] : nlohmann::json::array()},
                          {"deform", nullptr}};
  // The handles the edit moved or held, by name (the names of their surfaces in the handle meshes).
  nlohmann::json roles = nlohmann::json::object();
  if (plan.contains("handles") && plan["handles"].is_array()) {
    for (const auto& h : plan["handles"]) {
      const std::string role = h.value("role", std::string());
      if (!role.empty() && role != "untouched") roles[h.value("name", std::string())] = role;
    }
  }
  entry["handle_roles"] = roles;
  std::error_code ec;
  if (fs::is_regular_file(e.path / "deform.json", ec)) {
    const nlohmann::json d = read_json_file(e.path / "deform.json");
    nlohmann::json figures = nlohmann::json::object();
    for (const char* key : {"solve_seconds", "precompute_seconds", "handle_residual", "volume_change",
                            "salient_distortion", "inverted_tets", "tets", "iterations"}) {
      if (d.contains(key) && d[key].is_number()) figures[key] = d[key];
    }
    figures["converged"] = d.value("converged", false);
    figures["message"] = d.value("message", std::string());
    entry["deform"] = figures;
  }
  return entry;
}

// The strongest conditionals of a run's handles.json, with the names and DOF statistics of the
// two handles they relate; null when the run has no handle model.
nlohmann::json conditionals_of(const fs::path& run_folder, const std::string& run, int top) {
  std::error_code ec;
  const fs::path file = run_folder / "handles.json";
  if (!fs::is_regular_file(file, ec)) return nullptr;
  const nlohmann::json h = read_json_file(file);
  if (!h.contains("handles") || !h["handles"].is_array() || !h.contains("conditionals") || !h["conditionals"].is_array()) {
    throw InputError("not a handle model (no handles or conditionals list)", {file.string()});
  }
  const nlohmann::json& handles = h["handles"];
  const nlohmann::json& conditionals = h["conditionals"];
  auto dof_of = [&](int handle, const std::string& dof) {
    nlohmann::json out = {{"handle", handle}, {"dof", dof}, {"name", "handle " + std::to_string(handle)},
                          {"mean", nullptr}, {"std", nullptr}};
    if (handle < 0 || handle >= static_cast<int>(handles.size())) return out;
    const nlohmann::json& hd = handles[static_cast<std::size_t>(handle)];
    out["name"] = hd.value("name", out["name"].get<std::string>());
    if (hd.contains("dofs") && hd["dofs"].is_array()) {
      for (const auto& d : hd["dofs"]) {
        if (d.value("dof", std::string()) == dof) {
          out["mean"] = number_or_null(d, "mean");
          out["std"] = number_or_null(d, "std");
          out["state"] = d.value("state", std::string());
        }
      }
    }
    return out;
  };
  nlohmann::json items = nlohmann::json::array();
  int rank = 0;
  if (h.contains("significant") && h["significant"].is_array()) {
    for (const auto& index : h["significant"]) {
      if (rank >= top) break;
      if (!index.is_number_integer() || index.get<int>() < 0 || index.get<int>() >= static_cast<int>(conditionals.size())) {
        throw InputError("significant names conditional " + index.dump() + ", which the model does not have", {file.string()});
      }
      const nlohmann::json& c = conditionals[index.get<std::size_t>()];
      items.push_back({{"rank", rank},
                       {"index", index},
                       {"dependent", dof_of(c.value("dependent_handle", -1), c.value("dependent_dof", std::string()))},
                       {"source", dof_of(c.value("source_handle", -1), c.value("source_dof", std::string()))},
                       {"mean_dependent", number_or_null(c, "mean_dependent")},
                       {"mean_source", number_or_null(c, "mean_source")},
                       {"slope", number_or_null(c, "slope")},
                       {"residual_std", number_or_null(c, "residual_std")},
                       {"correlation", number_or_null(c, "correlation")},
                       {"count", c.value("count", 0)},
                       {"same_segment", c.value("same_segment", false)}});
      ++rank;
    }
  }
  return {{"run", run},
          {"handles", handles.size()},
          {"conditionals", conditionals.size()},
          {"significant", h.contains("significant") ? h["significant"].size() : 0},
          {"items", items}};
}

// One edited model in 3D: before (the model, the co-constrained handles) and after (the
// deformed model, the moved handles). Null when the edit has no deformed mesh.
nlohmann::json view_of(const fs::path& run_folder, const nlohmann::json& edit, const EditFolder& e, std::size_t max_faces,
                       std::vector<std::string>* notes) {
  const fs::path deformed_file = find_mesh(e.path, "deformed");
  if (deformed_file.empty()) return nullptr;
  const fs::path original_file = find_mesh(e.path, "original");
  const fs::path before_handles = find_mesh(run_folder / "co-constrained", e.shape);
  const fs::path after_handles = find_mesh(e.path, "handles");
  const std::string where = edit["run"].get<std::string>() + "/" + edit["folder"].get<std::string>();
  const Mesh deformed = read_mesh(deformed_file.string());
  nlohmann::json view = {{"run", edit["run"]}, {"folder", edit["folder"]}, {"task", e.task}, {"shape", e.shape},
                         {"values", edit["values"]}, {"before", nullptr}, {"after", nullptr}};
  VertexClustering clustering;
  if (!original_file.empty()) {
    const Mesh original = read_mesh(original_file.string());
    if (original.V.rows() != deformed.V.rows() || original.F.rows() != deformed.F.rows()) {
      throw InputError("the model before the edit has " + std::to_string(original.V.rows()) +
                       " vertices, the deformed one " + std::to_string(deformed.V.rows()) + "; rerun the run",
                       {original_file.string()});
    }
    clustering = cluster_vertices(original, max_faces);
    view["before"] = {{"mesh", mesh_payload(original, clustering)}, {"handles", nullptr}};
  } else {
    clustering = cluster_vertices(deformed, max_faces);
    notes->push_back(where + ": no original mesh beside the deformed one (a run of an older cohandle); the view shows "
                     "only the model after the edit");
  }
  if (clustering.decimated) {
    notes->push_back(where + ": the model has " + std::to_string(deformed.F.rows()) + " faces; shown decimated to " +
                     std::to_string(clustering.faces.rows()) + " by vertex clustering");
  }
  view["after"] = {{"mesh", mesh_payload(deformed, clustering)}, {"handles", nullptr}};
  auto handles_payload = [&](const fs::path& file) -> nlohmann::json {
    if (file.empty()) return nullptr;
    const Mesh m = read_mesh(file.string());
    return mesh_payload(m, cluster_vertices(m, max_faces));
  };
  if (!view["before"].is_null()) view["before"]["handles"] = handles_payload(before_handles);
  view["after"]["handles"] = handles_payload(after_handles);
  if (before_handles.empty() || after_handles.empty()) {
    notes->push_back(where + ": handle volumes " + std::string(before_handles.empty() ? "before" : "after") +
                     " the edit not found (co-constrained/" + e.shape + ".* and handles.*); the view shows the model only");
  }
  return view;
}

void replace_all(std::string* s, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; (at = s->find(from, at)) != std::string::npos; at += to.size()) s->replace(at, from.size(), to);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string escape_html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

nlohmann::json report_data(const std::string& dir_text, const ReportOptions& options) {
  const fs::path dir = fs::absolute(dir_text).lexically_normal();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError("no such folder; give the folder of a run (cohandle run) or of a sweep (cohandle sweep)", {dir.string()});
  }
  // The table is what `cohandle results` reads; it also decides whether this is a run or a sweep.
  const SweepResults results = read_sweep_results(dir.string());
  const bool sweep = fs::is_regular_file(dir / "sweep.json", ec);
  nlohmann::json data = {{"format", 1},
                         {"kind", sweep ? "sweep" : "run"},
                         {"title", results.name},
                         {"dir", dir.string()},
                         {"generated_by", "cohandle " + version()},
                         {"results", nlohmann::json::parse(format_sweep_results(results, ResultsFormat::Json))},
                         {"edits", nlohmann::json::array()},
                         {"conditionals", nullptr},
                         {"views", nlohmann::json::array()},
                         {"notes", nlohmann::json::array()}};
  std::vector<std::string> notes;
  int views = 0;
  struct ViewCandidate {
    int task;
    fs::path run_folder;
    EditFolder edit;
    nlohmann::json entry;
  };
  std::vector<ViewCandidate> candidates;
  for (const RunResult& r : results.runs) {
    if (r.status != "ok") continue;
    const fs::path folder = sweep ? dir / r.run : dir;
    const std::string run = sweep ? r.run : std::string(".");
    const nlohmann::json plugins = stage_plugins(folder);
    // A sweep shows the conditionals of its first run that has significant ones.
    if (data["conditionals"].is_null() || data["conditionals"]["items"].empty()) {
      nlohmann::json c = conditionals_of(folder, run, options.top_conditionals);
      if (!c.is_null()) data["conditionals"] = c;
    }
    for (const EditFolder& e : edit_folders(folder)) {
      nlohmann::json entry = edit_entry(run, r.values, plugins, sweep ? dir : folder, e);
      if (!sweep) entry["folder"] = fs::relative(e.path, folder).generic_string();
      if (!entry["deform"].is_null()) candidates.push_back({e.task, folder, e, entry});
      data["edits"].push_back(entry);
    }
  }
  // Views in task order, runs in order within a task: a sweep shows the first edit of every run
  // (say, of every deformer) before the second edit of any.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const ViewCandidate& a, const ViewCandidate& b) { return a.task < b.task; });
  for (const ViewCandidate& c : candidates) {
    if (views >= options.max_views) break;
    nlohmann::json view = view_of(c.run_folder, c.entry, c.edit, options.max_faces, &notes);
    if (!view.is_null()) {
      data["views"].push_back(view);
      ++views;
    }
  }
  int with_deformed = 0;
  for (const auto& e : data["edits"]) with_deformed += e["deform"].is_null() ? 0 : 1;
  if (with_deformed > views) {
    notes.push_back("3D views of the first " + std::to_string(views) + " of " + std::to_string(with_deformed) +
                    " deformed edits, in task then run order (cohandle report --views N shows more)");
  }
  if (sweep && !data["conditionals"].is_null()) {
    notes.push_back("the conditionals are those of run " + data["conditionals"]["run"].get<std::string>() +
                    ", the first successful run whose handle model has significant ones");
  }
  data["notes"] = notes;
  return data;
}

std::string report_html(const nlohmann::json& data, const std::string& script, const std::string& style) {
  if (lower(script).find("</script") != std::string::npos) {
    throw InputError("the report script contains '</script', which would end it early inside the page; rebuild the bundle");
  }
  if (lower(style).find("</style") != std::string::npos) {
    throw InputError("the report style sheet contains '</style', which would end it early inside the page; rebuild the bundle");
  }
  // "</" cannot occur in JSON outside strings, and inside them "<\/" reads back as "</".
  std::string json = data.dump();
  replace_all(&json, "</", "<\\/");
  const std::string title = data.contains("title") && data["title"].is_string() ? data["title"].get<std::string>() : "";
  std::string html;
  html.reserve(json.size() + script.size() + style.size() + 1024);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<meta name=\"generator\" content=\"" + escape_html(data.value("generated_by", std::string("cohandle"))) + "\">\n";
  html += "<title>cohandle report: " + escape_html(title) + "</title>\n";
  html += "<style>\n" + style + "\n</style>\n</head>\n<body>\n";
  html += "<div id=\"app\"><noscript>This report needs JavaScript (it fetches nothing).</noscript></div>\n";
  html += "<script type=\"application/json\" id=\"" + std::string(kDataId) + "\">" + json + "</script>\n";
  html += "<script>\n" + script + "\n</script>\n</body>\n</html>\n";
  return html;
}

nlohmann::json report_data_from_html(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"" + std::string(kDataId) + "\">";
  const std::size_t begin = html.find(open);
  if (begin == std::string::npos) throw InputError("not a cohandle report: no data block (" + std::string(kDataId) + ")");
  const std::size_t from = begin + open.size();
  const std::size_t end = html.find("</script>", from);
  if (end == std::string::npos) throw InputError("not a cohandle report: the data block does not end");
  nlohmann::json j = nlohmann::json::parse(html.substr(from, end - from), nullptr, false);
  if (j.is_discarded()) throw InputError("not a cohandle report: the data block is not JSON");
  return j;
}

ReportSummary write_report(const std::string& dir, const ReportOptions& options) {
  // The folder first: a wrong folder is the likelier mistake, and its message the more useful.
  const nlohmann::json data = report_data(dir, options);
  const fs::path bundle = options.bundle_dir.empty() ? fs::path(find_report_bundle(options.executable)) : fs::path(options.bundle_dir);
  std::error_code ec;
  for (const char* name : {kScript, kStyle}) {
    if (!fs::is_regular_file(bundle / name, ec)) {
      throw InputError("the report's browser bundle is missing; build it (ninja -C build cohandle_web, which needs node "
                       "and npm) or reinstall cohandle",
                       {(bundle / name).string()});
    }
  }
  const std::string script = read_text(bundle / kScript), style = read_text(bundle / kStyle);
  const std::string html = report_html(data, script, style);
  const fs::path out = options.out_file.empty() ? fs::path(dir) / "report.html" : fs::path(options.out_file);
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (!fs::is_directory(parent, ec)) throw InputError("the report's folder does not exist", {parent.string()});
  const fs::path tmp = parent / ("." + out.filename().string() + ".tmp-" + std::to_string(getpid()));
  {
    std::ofstream f(tmp, std::ios::binary);
    f << html;
    f.flush();
    if (!f) {
      f.close();
      fs::remove(tmp, ec);
      throw InputError("cannot write the report (disk full or folder not writable?)", {tmp.string()});
    }
  }
  fs::rename(tmp, out, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError("cannot put the report in place: " + ec.message(), {out.string()});
  }
  ReportSummary s;
  s.file = out.string();
  s.kind = data["kind"].get<std::string>();
  s.runs = static_cast<int>(data["results"]["runs"].size());
  s.edits = static_cast<int>(data["edits"].size());
  s.views = static_cast<int>(data["views"].size());
  s.bytes = html.size();
  for (const auto& n : data["notes"]) s.notes.push_back(n.get<std::string>());
  return s;
}

std::string find_report_bundle(const std::string& executable) {
  std::vector<fs::path> places;
  if (const char* env = std::getenv("COHANDLE_WEB_DIR"); env != nullptr && *env != '\0') places.emplace_back(env);
  if (!executable.empty()) {
    places.push_back((fs::absolute(executable).parent_path() / ".." / "share" / "cohandle" / "web").lexically_normal());
  }
#ifdef COHANDLE_INSTALL_WEB_DIR
  places.emplace_back(COHANDLE_INSTALL_WEB_DIR);
#endif
  std::error_code ec;
  std::string looked;
  for (const fs::path& p : places) {
    if (fs::is_regular_file(p / kScript, ec) && fs::is_regular_file(p / kStyle, ec)) return p.string();
    looked += (looked.empty() ? "" : ", ") + (p / kScript).string();
  }
  throw InputError("the report's browser bundle (" + std::string(kScript) + ") is not installed; looked for " + looked +
                   ". Build it with `ninja -C build cohandle_web` (needs node and npm: scripts/lib.sh installs them, "
                   "then reconfigure) or set COHANDLE_WEB_DIR to a folder that holds it");
}

}  // namespace cohandle
