#pragma once
// RandomStream: the generator's portable source of random numbers.
//
// std::mt19937_64 is specified bit for bit by the standard, but the standard distributions are
// not (libstdc++ and libc++ give different normals), so the transforms are our own.
#include <cstddef>
#include <cstdint>
#include <random>

namespace cohandle::generate_internal {

class RandomStream {
 public:
  /// One independent stream per (seed, model index), so results do not depend on the order in
  /// which models are made or on the number of threads.
  RandomStream(unsigned long long seed, std::size_t index);

  /// Uniform in [0, 1), 53 random bits.
  double uniform();
  /// Standard normal (Box-Muller; the second value of each pair is kept for the next call).
  double normal();

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace cohandle::generate_internal
