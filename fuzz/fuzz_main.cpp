// One libFuzzer executable per target of fuzz_targets.h; the target's name is compiled in
// (COHANDLE_FUZZ_TARGET), the build's plugin folder too (the pipeline and sweep targets validate
// against the plugins' parameter schemas). Built by scripts/fuzz with clang.
#include <cstddef>
#include <cstdint>

#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cohandle::fuzz::run_target(COHANDLE_FUZZ_TARGET, COHANDLE_FUZZ_PLUGIN_DIR, data, size);
  return 0;
}
