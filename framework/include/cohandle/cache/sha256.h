#pragma once
// Sha256: SHA-256 digests (OpenSSL's EVP interface) for the keys and payload checks of the
// stage cache (docs/cache.md).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "cohandle/export.h"

namespace cohandle {

/// An incremental SHA-256: add bytes in any number of pieces, then read the digest once.
class COHANDLE_EXPORT Sha256 {
 public:
  /// Throws std::runtime_error when the digest cannot be set up (OpenSSL without SHA-256).
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  /// Adds `size` bytes at `data`.
  Sha256& add(const void* data, std::size_t size);
  /// Adds the text's length (8 bytes, little-endian) and then its bytes, so that consecutive
  /// strings cannot run into each other ("ab","c" differs from "a","bc").
  Sha256& add(const std::string& text);
  /// Adds `value` as 8 little-endian bytes.
  Sha256& add(std::uint64_t value);
  /// The digest as 64 lower-case hex digits; the object cannot be used afterwards.
  std::string hex();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// SHA-256 of `bytes`, as 64 lower-case hex digits.
COHANDLE_EXPORT std::string sha256_hex(const std::string& bytes);

/// SHA-256 of the content of the file at `path`, as 64 lower-case hex digits. Throws
/// std::runtime_error naming the file when it cannot be read.
COHANDLE_EXPORT std::string sha256_file(const std::string& path);

}  // namespace cohandle
