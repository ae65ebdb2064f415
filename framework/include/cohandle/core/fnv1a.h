#pragma once
// Fnv1a: a fixed, portable 64-bit hash (FNV-1a) for deriving random streams from a run's seed
// and names, so that results depend neither on the thread nor on the order of work.
#include <cstddef>
#include <cstdint>
#include <string>

namespace cohandle {

class Fnv1a {
 public:
  Fnv1a& add(const void* data, std::size_t size) {
    const unsigned char* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= bytes[i];
      hash_ *= 0x100000001b3ULL;
    }
    return *this;
  }
  Fnv1a& add(std::uint64_t value) {
    unsigned char bytes[8];
    for (int i = 0; i < 8; ++i) bytes[i] = static_cast<unsigned char>(value >> (8 * i));
    return add(bytes, 8);
  }
  Fnv1a& add(const std::string& text) { return add(text.data(), text.size()).add(text.size()); }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

}  // namespace cohandle
