#pragma once
// The contact graph of handles (YK14 §4.4, Fig. 10a).
#include <vector>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/handle_model.h"

namespace cohandle {

/// Whether surfaces a (of volume va) and b (of volume vb) come within `distance`: any vertex of
/// one's faces or any of its samples within `distance` of a triangle of the other. Surfaces
/// without faces are compared sample to sample.
COHANDLE_EXPORT bool surfaces_touch(const Mesh& va, const Surface& a, const Mesh& vb, const Surface& b,
                                    double distance);

/// Handle-level contacts: per model, every pair of handle instances that touch (same segment or
/// not); edges a < b counted once per model, sorted by (a, b). Self contacts are dropped.
COHANDLE_EXPORT std::vector<ContactEdge> contact_graph(const std::vector<Abstraction>& abstractions,
                                                       const std::vector<Handle>& handles, double distance,
                                                       int threads);

}  // namespace cohandle
