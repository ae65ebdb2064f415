#include "cohandle/cache/explain_runs.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "cohandle/error.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

struct RunKeys {
  std::vector<std::string> order;             ///< items in the run's order
  std::map<std::string, nlohmann::json> items;  ///< item -> {key, components}
};

RunKeys read_keys(const std::string& folder) {
  std::error_code ec;
  if (!fs::exists(fs::path(folder) / "results.json", ec)) {
    throw InputError("not a run folder (no results.json); give the output folders of two cohandle runs", {folder});
  }
  const fs::path file = fs::path(folder) / "keys.json";
  std::ifstream in(file);
  if (!in) {
    throw InputError("this run has no keys.json (it was made by a cohandle that did not record stage keys); run "
                     "it again to compare it", {file.string()});
  }
  RunKeys keys;
  try {
    nlohmann::json j = nlohmann::json::parse(in);
    for (const nlohmann::json& item : j.at("items")) {
      const std::string name = item.at("item").get<std::string>();
      if (keys.items.emplace(name, item).second) keys.order.push_back(name);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("keys.json is not readable: ") + e.what(), {file.string()});
  }
  return keys;
}

bool is_hash(const std::string& s) {
  return s.size() == 64 && s.find_first_not_of("0123456789abcdef") == std::string::npos;
}

std::string show(const nlohmann::json& v) {
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    if (is_hash(s)) return s.substr(0, 12);
    return s.size() > 60 ? s.substr(0, 57) + "..." : s;
  }
  std::string text = v.dump();
  return text.size() > 60 ? text.substr(0, 57) + "..." : text;
}

// The differing leaves of two component objects ("params.bandwidth 0.1 -> 0.2"), "inputs" aside.
void diff(const std::string& path, const nlohmann::json& a, const nlohmann::json& b, std::vector<std::string>* out) {
  if (a.is_object() && b.is_object()) {
    std::set<std::string> names;
    for (auto it = a.begin(); it != a.end(); ++it) names.insert(it.key());
    for (auto it = b.begin(); it != b.end(); ++it) names.insert(it.key());
    for (const std::string& name : names) {
      if (path.empty() && name == "inputs") continue;
      const std::string p = path.empty() ? name : path + "." + name;
      if (!a.contains(name)) {
        out->push_back(p + " added: " + show(b[name]));
      } else if (!b.contains(name)) {
        out->push_back(p + " removed (was " + show(a[name]) + ")");
      } else {
        diff(p, a[name], b[name], out);
      }
    }
    return;
  }
  if (a != b) out->push_back(path + " " + show(a) + " -> " + show(b));
}

// Each input reference as name -> (upstream item, sha256); a list of references becomes
// name[i] entries named by their items.
std::map<std::string, std::pair<std::string, std::string>> input_refs(const nlohmann::json& components) {
  std::map<std::string, std::pair<std::string, std::string>> out;
  if (!components.contains("inputs")) return out;
  for (auto it = components["inputs"].begin(); it != components["inputs"].end(); ++it) {
    auto add = [&](const nlohmann::json& ref, const std::string& name) {
      out[name] = {ref.value("item", ""), ref.value("sha256", "")};
    };
    if (it.value().is_array()) {
      for (const nlohmann::json& ref : it.value()) add(ref, it.key() + ":" + ref.value("item", ""));
    } else {
      add(it.value(), it.key());
    }
  }
  return out;
}

std::string stage_of(const std::string& item, const nlohmann::json& entry) {
  const std::string stage = entry.at("components").value("stage", "");
  if (!stage.empty()) return stage;
  return item.substr(0, item.find('['));
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : sep) + p;
  return out;
}

// The first few of a long list, then how many more: a changed input of every shape would
// otherwise repeat the whole collection on every item's line (19 shapes on each of 19 lines).
std::string join_some(const std::vector<std::string>& parts, const std::string& sep, const std::string& rest) {
  constexpr std::size_t kShown = 3;
  if (parts.size() <= kShown + 1) return join(parts, sep);
  return join(std::vector<std::string>(parts.begin(), parts.begin() + kShown), sep) + sep + "and " +
         std::to_string(parts.size() - kShown) + " more" + rest;
}

}  // namespace

RunComparison compare_runs(const std::string& run_a, const std::string& run_b) {
  const RunKeys a = read_keys(run_a);
  const RunKeys b = read_keys(run_b);
  RunComparison result;

  // What changed in an item itself, not through its inputs.
  auto direct = [&](const std::string& item) {
    const nlohmann::json& ca = a.items.at(item).at("components");
    const nlohmann::json& cb = b.items.at(item).at("components");
    std::vector<std::string> changes;
    diff("", ca, cb, &changes);
    // Another plugin brings its own library, version and parameters: the plugin is the change.
    if (ca.value("plugin", "") != cb.value("plugin", "")) {
      std::vector<std::string> kept;
      for (const std::string& c : changes) {
        const std::string head = c.substr(0, c.find_first_of(". "));
        if (head != "plugin_name" && head != "plugin_version" && head != "library_sha256" && head != "params") kept.push_back(c);
      }
      changes = kept;
    }
    return changes;
  };
  // The origins of an item's change, found by following changed inputs upstream.
  std::map<std::string, std::vector<std::string>> origin_memo;
  std::function<std::vector<std::string>(const std::string&)> origins = [&](const std::string& item) {
    auto memo = origin_memo.find(item);
    if (memo != origin_memo.end()) return memo->second;
    origin_memo[item] = {};  // a cycle cannot happen in keys.json; this only stops a malformed one
    std::vector<std::string> found;
    const bool in_a = a.items.count(item) > 0, in_b = b.items.count(item) > 0;
    if (!in_a || !in_b) {
      found.push_back(item + (in_b ? " added" : " removed"));
    } else if (a.items.at(item).at("key") != b.items.at(item).at("key")) {
      const std::vector<std::string> changes = direct(item);
      if (!changes.empty()) found.push_back(item + ": " + join(changes, ", "));
      const auto ra = input_refs(a.items.at(item).at("components"));
      const auto rb = input_refs(b.items.at(item).at("components"));
      std::set<std::string> names;
      for (const auto& [n, r] : ra) names.insert(n);
      for (const auto& [n, r] : rb) names.insert(n);
      for (const std::string& n : names) {
        const auto ia = ra.find(n), ib = rb.find(n);
        if (ia != ra.end() && ib != rb.end() && ia->second == ib->second) continue;
        const std::string upstream = ib != rb.end() ? ib->second.first : ia->second.first;
        for (const std::string& o : origins(upstream)) {
          if (std::find(found.begin(), found.end(), o) == found.end()) found.push_back(o);
        }
      }
    }
    origin_memo[item] = found;
    return found;
  };

  // Items by stage, in the order the stages ran (B's order, then what only A had).
  std::vector<std::string> stages;
  std::map<std::string, std::vector<std::string>> by_stage;
  auto add_item = [&](const std::string& item, const nlohmann::json& entry) {
    const std::string stage = stage_of(item, entry);
    if (!by_stage.count(stage)) stages.push_back(stage);
    auto& list = by_stage[stage];
    if (std::find(list.begin(), list.end(), item) == list.end()) list.push_back(item);
  };
  for (const std::string& item : b.order) add_item(item, b.items.at(item));
  for (const std::string& item : a.order) add_item(item, a.items.at(item));

  std::set<std::string> all_origins;
  for (const std::string& stage : stages) {
    const std::vector<std::string>& items = by_stage[stage];
    int same = 0;
    std::vector<std::string> details;
    for (const std::string& item : items) {
      const bool in_a = a.items.count(item) > 0, in_b = b.items.count(item) > 0;
      if (!in_a || !in_b) {
        ++(in_b ? result.added : result.removed);
        details.push_back(item + ": " + (in_b ? "only in " + run_b : "only in " + run_a));
        continue;
      }
      if (a.items.at(item).at("key") == b.items.at(item).at("key")) {
        ++same;
        continue;
      }
      ++result.changed;
      std::vector<std::string> why = direct(item);
      const auto ra = input_refs(a.items.at(item).at("components"));
      const auto rb = input_refs(b.items.at(item).at("components"));
      std::map<std::string, std::vector<std::string>> changed_inputs;  // input name (grouped) -> upstream items
      std::set<std::string> names;
      for (const auto& [n, r] : ra) names.insert(n);
      for (const auto& [n, r] : rb) names.insert(n);
      std::vector<std::vector<std::string>> causes;  // per changed input, its origins
      for (const std::string& n : names) {
        const auto ia = ra.find(n), ib = rb.find(n);
        if (ia != ra.end() && ib != rb.end() && ia->second == ib->second) continue;
        const std::string upstream = ib != rb.end() ? ib->second.first : ia->second.first;
        changed_inputs[n.substr(0, n.find(':'))].push_back(upstream);
        causes.push_back(origins(upstream));
      }
      // The most specific causes first (an abstraction's own shape before the segmentation that
      // every shape changed), so that the few a long list shows are the item's own.
      std::stable_sort(causes.begin(), causes.end(),
                       [](const auto& x, const auto& y) { return x.size() < y.size(); });
      std::vector<std::string> because;
      for (const auto& list : causes) {
        for (const std::string& o : list) {
          if (std::find(because.begin(), because.end(), o) == because.end()) because.push_back(o);
        }
      }
      for (const auto& [input, upstream] : changed_inputs) {
        // A list of inputs (one per shape) names which of them changed.
        const bool listed = ra.count(input) == 0 && rb.count(input) == 0;
        why.push_back("input " + input + (listed ? " (" + join_some(upstream, ", ", "") + ")" : "") + " changed");
      }
      std::string line = item + ": " + join(why, "; ");
      if (!because.empty()) line += " (because " + join_some(because, "; ", ", listed at the origin") + ")";
      details.push_back(line);
      for (const std::string& o : origins(item)) all_origins.insert(o);
    }
    result.same += same;
    const int changed = static_cast<int>(items.size()) - same;
    if (changed == 0) {
      result.lines.push_back(stage + ": same" + (items.size() > 1 ? " (" + std::to_string(items.size()) + " items)" : ""));
    } else if (items.size() == 1) {
      result.lines.push_back(details.front());
    } else {
      result.lines.push_back(stage + ": " + std::to_string(changed) + " of " + std::to_string(items.size()) + " changed");
      for (const std::string& d : details) result.lines.push_back("  " + d);
    }
  }
  // Origins in the order their stages ran.
  for (const std::string& stage : stages) {
    for (const std::string& item : by_stage[stage]) {
      for (const std::string& o : all_origins) {
        if (o.rfind(item + ":", 0) == 0 || o == item + " added" || o == item + " removed") {
          if (std::find(result.origins.begin(), result.origins.end(), o) == result.origins.end()) result.origins.push_back(o);
        }
      }
    }
  }
  return result;
}

std::string format_run_comparison(const RunComparison& c) {
  std::string out;
  if (c.changed == 0 && c.added == 0 && c.removed == 0) {
    out += "same keys: every stage's result would be loaded from the cache (" + std::to_string(c.same) + " items)\n";
  } else {
    out += "changed at the origin:\n";
    for (const std::string& o : c.origins) out += "  " + o + "\n";
    if (c.origins.empty()) out += "  (items added or removed only)\n";
  }
  out += "per stage:\n";
  for (const std::string& line : c.lines) out += "  " + line + "\n";
  return out;
}

}  // namespace cohandle
