#pragma once
// Stage: the base of every algorithm a plugin provides, and the context a stage runs in.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>

#include "cohandle/export.h"

namespace cohandle {

/// The pipeline stages, in the order they run (DESIGN.md, "Stages and their contracts").
enum class StageKind { Segment, Abstract, Cluster, Propagate, Deform };

/// "segment", "abstract", "cluster", "propagate", "deform".
COHANDLE_EXPORT std::string to_string(StageKind kind);
COHANDLE_EXPORT std::optional<StageKind> stage_kind_from_string(const std::string& name);

/// What the host gives a running stage.
struct StageContext {
  int threads = 1;                ///< worker threads the stage may use (>= 1)
  unsigned long long seed = 0;    ///< the run's seed; stages derive their own streams from it
  /// Called with (done, total) as per-shape work completes; may be empty. Thread-safe.
  std::function<void(std::size_t, std::size_t)> progress;
};

class COHANDLE_EXPORT Stage {
 public:
  virtual ~Stage();
  virtual StageKind kind() const = 0;
};

}  // namespace cohandle
