#pragma once
// parallel_for: runs fn(i) for i in [0, n) on up to `threads` threads.
//
// Work items are independent and each writes only its own output slot, so results do not
// depend on the thread count. The first exception thrown by any item is rethrown on the
// calling thread after all workers stop (remaining items are skipped).
#include <cstddef>
#include <functional>

#include "cohandle/export.h"

namespace cohandle {

/// `threads` <= 0 means all hardware threads.
COHANDLE_EXPORT void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& fn);

/// Resolves a thread count: <= 0 -> hardware concurrency (at least 1).
COHANDLE_EXPORT int resolve_threads(int threads);

}  // namespace cohandle
