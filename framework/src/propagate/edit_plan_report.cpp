// A readable summary of an edit plan.
#include "cohandle/propagate/edit_plan_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace cohandle {

namespace {

std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

std::string pad(const std::string& s, std::size_t width) { return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' '); }

void list_violations(std::ostringstream& out, const std::vector<SoftConstraintViolation>& v, int top) {
  for (std::size_t i = 0; i < v.size() && static_cast<int>(i) < top; ++i) {
    out << "    " << pad(v[i].label, 64) << "z " << num(v[i].z) << " (value " << num(v[i].value) << ", expected "
        << num(v[i].expected) << ")" << (v[i].untouched ? " untouched" : "") << "\n";
  }
  if (static_cast<int>(v.size()) > top) out << "    ... " << v.size() - static_cast<std::size_t>(top) << " more\n";
}

}  // namespace

std::string format_edit_plan(const EditPlan& plan, int top_terms) {
  std::ostringstream out;
  out << "Task " << plan.task << ": " << plan.kind << " on '" << plan.shape_id << "', constraints " << plan.constraints
      << ", solver " << plan.plugin << "\n";
  out << "  " << plan.status << " after " << plan.iterations << " iterations in " << num(plan.seconds) << " s"
      << (plan.message.empty() ? "" : " (" + plan.message + ")") << "\n";
  out << "  objective " << num(plan.objective_before) << " -> " << num(plan.objective) << " over " << plan.terms
      << " terms and " << plan.variables << " variables\n";
  if (!plan.user_values.empty()) {
    out << "\nUser values\n";
    for (const ResolvedDofValue& u : plan.user_values) {
      out << "  " << pad(u.handle_name + " " + to_string(u.dof), 40) << pad(u.requested, 8) << num(u.before) << " -> "
          << num(u.value) << (u.beyond_range ? "  beyond range" : "") << "\n";
    }
  }
  if (!plan.silhouettes.empty()) {
    out << "\nSilhouettes (free-form edits)\n";
    for (const SilhouetteEdit& e : plan.silhouettes) {
      const Silhouette& sil = e.silhouette;
      out << "  " << pad(e.handle_name, 40) << sil.view << " view, " << sil.outline << " outline, " << sil.space
          << " space, far side " << sil.far_side << ", " << sil.points.size() << " points\n";
    }
  }
  if (!plan.notes.empty()) {
    out << "\nNotes\n";
    for (const std::string& n : plan.notes) out << "  - " << n << "\n";
  }
  int counts[4] = {0, 0, 0, 0};
  for (const PlannedHandle& h : plan.handles) ++counts[static_cast<int>(h.role)];
  out << "\nHandles: " << counts[0] << " user-edited, " << counts[1] << " anchored, " << counts[2] << " system-set, "
      << counts[3] << " untouched\n";
  for (const PlannedHandle& h : plan.handles) {
    if (h.role == HandleRole::Untouched) continue;
    std::string changes;
    for (const auto& [dof, after] : h.values) {
      const auto b = h.before.find(dof);
      if (b != h.before.end() && std::abs(b->second - after) > 1e-12 * std::max(1.0, std::abs(after))) {
        changes += (changes.empty() ? "" : ", ") + dof + " " + num(b->second) + " -> " + num(after);
      }
    }
    out << "  " << pad("#" + std::to_string(h.handle), 5) << pad(h.name, 30) << pad(to_string(h.role), 12)
        << (changes.empty() ? "unchanged" : changes) << "\n";
    out << "       " << h.reason << "\n";
    for (const auto& [dof, terms] : h.provenance) {
      std::vector<TermProvenance> sorted = terms;
      std::stable_sort(sorted.begin(), sorted.end(),
                       [](const TermProvenance& a, const TermProvenance& b) { return a.weight > b.weight; });
      for (std::size_t i = 0; i < sorted.size() && static_cast<int>(i) < top_terms; ++i) {
        out << "       " << dof << " <- " << pad(sorted[i].label, 60) << "w " << num(sorted[i].weight) << ", residual "
            << num(sorted[i].residual_before) << " -> " << num(sorted[i].residual_after) << "\n";
      }
      if (static_cast<int>(sorted.size()) > top_terms) {
        out << "       " << dof << " <- ... " << sorted.size() - static_cast<std::size_t>(top_terms) << " more terms\n";
      }
    }
  }
  out << "\nSoft constraints violated (|z| > " << num(plan.soft_sigmas) << "): " << plan.violations_before.size()
      << " before, " << plan.violations_after.size() << " after ("
      << std::count_if(plan.violations_after.begin(), plan.violations_after.end(),
                       [](const SoftConstraintViolation& v) { return v.untouched; })
      << " of them with an untouched handle)\n";
  if (!plan.violations_after.empty()) {
    out << "  after:\n";
    list_violations(out, plan.violations_after, top_terms);
  }
  return out.str();
}

}  // namespace cohandle
