#include "cohandle/plugin/plugin_host.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

#include <boost/filesystem/operations.hpp>

#include "loaded_library.h"
#include "scan_library.h"

namespace cohandle {

namespace {

namespace fs = boost::filesystem;

struct ScanList {
  std::vector<std::string> libraries;
  std::vector<std::string> warnings;
};

// Every library the search path names, in priority order, each file once.
ScanList list_libraries(const std::vector<std::string>& search_path) {
  ScanList list;
  std::set<std::string> seen;
  // Absolute, so that creating a stage later does not depend on the working folder.
  auto add = [&](const fs::path& file) {
    boost::system::error_code ec;
    const fs::path absolute = fs::absolute(file).lexically_normal();
    fs::path canonical = fs::canonical(absolute, ec);
    if (seen.insert(ec ? absolute.string() : canonical.string()).second) list.libraries.push_back(absolute.string());
  };
  for (const std::string& entry : search_path) {
    boost::system::error_code ec;
    if (fs::is_directory(entry, ec)) {
      std::vector<fs::path> found;
      fs::directory_iterator it(entry, ec), end;
      for (; !ec && it != end; it.increment(ec)) {
        boost::system::error_code file_ec;
        if (it->path().extension() == ".so" && fs::is_regular_file(it->path(), file_ec)) found.push_back(it->path());
      }
      if (ec) list.warnings.push_back("cannot list plugin folder " + entry + ": " + ec.message());
      // Directory order is arbitrary; name order makes "the first one wins" reproducible.
      std::sort(found.begin(), found.end());
      for (const fs::path& f : found) add(f);
    } else if (fs::exists(entry, ec)) {
      add(entry);
    }
    // Missing entries are normal: the default folders exist in only one of the two layouts.
  }
  return list;
}

}  // namespace

struct PluginHost::Impl {
  Options options;
  std::vector<PluginInfo> plugins;
  std::vector<BrokenLibrary> broken;
  std::vector<std::string> warnings;
  /// (kind, stage name) -> (index into plugins, index into its stages); the first one wins.
  std::map<std::pair<StageKind, std::string>, std::pair<std::size_t, std::size_t>> stages;

  void add(PluginInfo info) {
    for (const PluginInfo& p : plugins) {
      if (p.name == info.name) {
        warnings.push_back("plugin '" + info.name + "' is provided by both " + p.library_path + " (used) and " +
                           info.library_path + " (ignored)");
        return;
      }
    }
    const std::size_t plugin_index = plugins.size();
    for (std::size_t s = 0; s < info.stages.size(); ++s) {
      const StageInfo& stage = info.stages[s];
      auto [it, inserted] = stages.emplace(std::make_pair(stage.kind, stage.name), std::make_pair(plugin_index, s));
      if (!inserted) {
        const PluginInfo& first = plugins[it->second.first];
        warnings.push_back("stage " + to_string(stage.kind) + ":" + stage.name + " is provided by both plugin '" +
                           first.name + "' (" + first.library_path + ", used) and plugin '" + info.name + "' (" +
                           info.library_path + ", ignored)");
      }
    }
    plugins.push_back(std::move(info));
  }
};

bool PluginHost::Options::is_valid(std::string* why) const {
  if (!(scan_timeout_seconds > 0.0) || !std::isfinite(scan_timeout_seconds)) {
    if (why) *why = "scan_timeout_seconds is " + std::to_string(scan_timeout_seconds) + ", must be > 0 and finite";
    return false;
  }
  return true;
}

PluginHost::PluginHost(Options options) : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("PluginHost::Options: " + why);
  impl_->options = std::move(options);
  ScanList list = list_libraries(impl_->options.search_path);
  impl_->warnings = std::move(list.warnings);
  for (const std::string& library : list.libraries) {
    detail::ScanResult scanned = impl_->options.scan_in_child
                                     ? detail::scan_library_in_child(library, impl_->options.scan_timeout_seconds)
                                     : detail::scan_library_in_process(library);
    if (scanned.plugin) {
      // The child reports the path it was given; keep the host's spelling either way.
      scanned.plugin->library_path = library;
      impl_->add(std::move(*scanned.plugin));
    } else {
      impl_->broken.push_back({library, scanned.reason});
    }
  }
}

PluginHost::~PluginHost() = default;

const std::vector<PluginInfo>& PluginHost::plugins() const { return impl_->plugins; }
const std::vector<BrokenLibrary>& PluginHost::broken() const { return impl_->broken; }
const std::vector<std::string>& PluginHost::warnings() const { return impl_->warnings; }
const std::vector<std::string>& PluginHost::search_path() const { return impl_->options.search_path; }

const PluginInfo* PluginHost::find_plugin(StageKind kind, const std::string& name) const {
  auto it = impl_->stages.find({kind, name});
  return it == impl_->stages.end() ? nullptr : &impl_->plugins[it->second.first];
}

const StageInfo* PluginHost::find_stage(StageKind kind, const std::string& name) const {
  auto it = impl_->stages.find({kind, name});
  return it == impl_->stages.end() ? nullptr : &impl_->plugins[it->second.first].stages[it->second.second];
}

const PluginInfo* PluginHost::find_plugin_by_name(const std::string& name) const {
  for (const PluginInfo& p : impl_->plugins) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::vector<std::string> PluginHost::stage_names(StageKind kind) const {
  std::vector<std::string> names;
  for (const auto& entry : impl_->stages) {
    if (entry.first.first == kind) names.push_back(entry.first.second);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::shared_ptr<Stage> PluginHost::create(StageKind kind, const std::string& name, const nlohmann::json& params) {
  const PluginInfo* plugin = find_plugin(kind, name);
  const StageInfo* info = find_stage(kind, name);
  if (plugin == nullptr || info == nullptr) {
    std::string known;
    for (const std::string& n : stage_names(kind)) known += (known.empty() ? "" : ", ") + n;
    throw PluginError("(none)", name,
                      "no " + to_string(kind) + " stage of this name on the plugin search path (known: " +
                          (known.empty() ? std::string("none") : known) + "); see `cohandle plugins list`");
  }
  if (!params.is_null() && !params.is_object()) {
    throw PluginError(plugin->name, name, "parameters must be a JSON object, got " + params.dump());
  }
  nlohmann::json full = params.is_null() ? nlohmann::json::object() : params;
  for (const ParamSpec& spec : info->schema.params) {
    if (!full.contains(spec.name)) full[spec.name] = spec.default_value;
  }

  detail::LoadedLibrary loaded;
  try {
    loaded = detail::load_plugin_library(plugin->library_path);
  } catch (const PluginError& e) {
    throw PluginError(plugin->name, name, e.message() + " (" + plugin->library_path + ")");
  }
  const cohandle_plugin_manifest& m = *loaded.manifest;
  std::uint32_t index = m.stage_count;
  for (std::uint32_t i = 0; i < m.stage_count; ++i) {
    const cohandle_stage_entry& e = m.stages[i];
    if (e.kind && e.name && to_string(kind) == e.kind && name == e.name) index = i;
  }
  if (index == m.stage_count || m.create_stage == nullptr || m.destroy_stage == nullptr) {
    throw PluginError(plugin->name, name, "the library no longer provides this stage (" + plugin->library_path + ")");
  }

  char error[2048] = {0};
  void* raw = nullptr;
  const std::string params_text = full.dump();
  try {
    raw = m.create_stage(index, params_text.c_str(), error, sizeof error);
  } catch (...) {
    // create_stage is a C entry point; a hand-written one that throws is still contained.
    throw PluginError(plugin->name, name, "the stage factory threw instead of reporting an error");
  }
  if (raw == nullptr) {
    error[sizeof error - 1] = '\0';
    throw PluginError(plugin->name, name, error[0] ? std::string(error) : "the stage factory failed without a reason");
  }

  // The deleter owns a reference to the library: the object's code lives there.
  auto destroy = m.destroy_stage;
  std::shared_ptr<boost::dll::shared_library> library = loaded.library;
  std::shared_ptr<Stage> stage(static_cast<Stage*>(raw),
                               [destroy, library](Stage* s) { destroy(static_cast<void*>(s)); });
  if (stage->kind() != kind) {
    throw PluginError(plugin->name, name,
                      "declared as a " + to_string(kind) + " stage but created a " + to_string(stage->kind()));
  }
  return stage;
}

}  // namespace cohandle
