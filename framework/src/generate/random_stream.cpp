#include "random_stream.h"

#include <cmath>

namespace cohandle::generate_internal {

namespace {

// SplitMix64 finaliser: spreads nearby (seed, index) pairs over unrelated engine states.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

RandomStream::RandomStream(unsigned long long seed, std::size_t index)
    : engine_(mix(mix(static_cast<std::uint64_t>(seed)) ^ mix(0x5eed0000ULL + static_cast<std::uint64_t>(index)))) {}

double RandomStream::uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

double RandomStream::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double two_pi = 6.283185307179586476925;
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  spare_ = radius * std::sin(two_pi * u2);
  has_spare_ = true;
  return radius * std::cos(two_pi * u2);
}

}  // namespace cohandle::generate_internal
