#include "cohandle/learn/handle_report.h"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <vector>

namespace cohandle {

namespace {

std::string fixed(double x, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, x);
  return buffer;
}

std::string handle_name(const HandleModel& m, int h) {
  if (h < 0 || static_cast<std::size_t>(h) >= m.handles.size()) return "-";
  return m.handles[static_cast<std::size_t>(h)].name + " (#" + std::to_string(h) + ")";
}

std::string pad(const std::string& s, std::size_t width) {
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

}  // namespace

std::string format_handle_summary(const HandleModel& m, int top_conditionals) {
  std::ostringstream out;
  std::size_t free_dofs = 0;
  for (const Handle& h : m.handles) {
    for (const DofStatistics& d : h.dofs) free_dofs += d.state != DofState::Fixed ? 1 : 0;
  }
  out << "Handle model of '" << m.category << "': " << m.handles.size() << " handles, " << free_dofs
      << " free or ranged DOFs, " << m.conditionals.size() << " conditionals, " << m.contacts.size()
      << " contacts\n\n";

  std::size_t name_width = 6;
  for (const Handle& h : m.handles) name_width = std::max(name_width, h.name.size() + 6);
  out << pad("#", 5) << pad("HANDLE", name_width) << pad("FAMILY", 10) << pad("Pp/Ps/Pc", 16) << pad("N", 5)
      << pad("FREE DOFS", 26) << "ANCHOR\n";
  for (std::size_t i = 0; i < m.handles.size(); ++i) {
    const Handle& h = m.handles[i];
    std::string dofs;
    for (const DofStatistics& d : h.dofs) {
      if (d.state == DofState::Fixed) continue;
      dofs += (dofs.empty() ? "" : " ") + to_string(d.dof) + (d.state == DofState::Ranged ? "~" : "");
    }
    int anchor = i < m.anchors.size() ? m.anchors[i] : -1;
    out << pad(std::to_string(i), 5) << pad(h.name, name_width) << pad(to_string(h.family), 10)
        << pad(fixed(h.p_plane, 2) + "/" + fixed(h.p_sphere, 2) + "/" + fixed(h.p_cylinder, 2), 16)
        << pad(std::to_string(h.instances.size()), 5) << pad(dofs.empty() ? "-" : dofs, 26)
        << (anchor < 0 ? std::string("-") : handle_name(m, anchor)) << "\n";
  }

  // The most significant statistics (the relation forest's edges between distinct quantities);
  // a model without them lists its strongest conditionals.
  const bool forest = !m.significant.empty() || !m.identities.empty();
  // With relations only among identities (a near noise-free collection), the identities are listed.
  std::vector<int> ranked = m.significant.empty() ? m.identities : m.significant;
  if (!forest) {
    for (std::size_t k = 0; k < m.conditionals.size(); ++k) ranked.push_back(static_cast<int>(k));
  }
  const std::size_t shown = std::min<std::size_t>(ranked.size(), static_cast<std::size_t>(std::max(0, top_conditionals)));
  if (forest) {
    out << "\nMost significant statistics (" << (m.significant.empty() ? 0 : shown) << " of " << m.significant.size()
        << " relations; " << m.identities.size() << " identities and " << m.conditionals.size()
        << " conditionals in all): E[dependent | source]\n";
    if (m.significant.empty()) out << "  no relations beyond identities; the strongest identities:\n";
  } else {
    out << "\nStrongest conditionals (" << shown << " of " << m.conditionals.size() << "): E[dependent | source]\n";
  }
  for (std::size_t r = 0; r < shown; ++r) {
    const Conditional& c = m.conditionals.at(static_cast<std::size_t>(ranked[r]));
    out << "  " << handle_name(m, c.dependent_handle) << " " << to_string(c.dependent_dof) << "  |  "
        << handle_name(m, c.source_handle) << " " << to_string(c.source_dof) << "   rho " << fixed(c.correlation, 3)
        << ", slope " << fixed(c.slope, 3) << ", residual std " << fixed(c.residual_std, 4) << ", models " << c.count
        << "\n";
  }
  return out.str();
}

}  // namespace cohandle
