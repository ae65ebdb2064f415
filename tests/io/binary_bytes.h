#pragma once
// Builds binary fixtures (PLY, STL) byte by byte in a chosen byte order.
#include <cstdint>
#include <cstring>
#include <string>

namespace cohandle_io_test {

class BinaryBytes {
 public:
  explicit BinaryBytes(bool big_endian = false) : big_endian_(big_endian) {}
  template <typename T>
  BinaryBytes& put(T value) {
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    const std::uint16_t probe = 1;
    unsigned char first;
    std::memcpy(&first, &probe, 1);
    const bool host_big = first == 0;
    if (host_big != big_endian_) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
    }
    bytes_.append(reinterpret_cast<const char*>(raw), sizeof(T));
    return *this;
  }
  BinaryBytes& text(const std::string& s) {
    bytes_ += s;
    return *this;
  }
  const std::string& str() const { return bytes_; }

 private:
  bool big_endian_;
  std::string bytes_;
};

}  // namespace cohandle_io_test
