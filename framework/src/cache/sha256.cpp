#include "cohandle/cache/sha256.h"

#include <fstream>
#include <stdexcept>
#include <vector>

#include <openssl/evp.h>

namespace cohandle {

struct Sha256::Impl {
  EVP_MD_CTX* context = nullptr;
  bool finished = false;
};

Sha256::Sha256() : impl_(std::make_unique<Impl>()) {
  impl_->context = EVP_MD_CTX_new();
  if (impl_->context == nullptr || EVP_DigestInit_ex(impl_->context, EVP_sha256(), nullptr) != 1) {
    if (impl_->context != nullptr) EVP_MD_CTX_free(impl_->context);
    throw std::runtime_error("SHA-256 is not available from OpenSSL");
  }
}

Sha256::~Sha256() { EVP_MD_CTX_free(impl_->context); }

Sha256& Sha256::add(const void* data, std::size_t size) {
  if (impl_->finished) throw std::logic_error("Sha256::add after hex()");
  if (size > 0 && EVP_DigestUpdate(impl_->context, data, size) != 1) throw std::runtime_error("SHA-256 update failed");
  return *this;
}

Sha256& Sha256::add(std::uint64_t value) {
  unsigned char bytes[8];
  for (int i = 0; i < 8; ++i) bytes[i] = static_cast<unsigned char>(value >> (8 * i));
  return add(bytes, 8);
}

Sha256& Sha256::add(const std::string& text) {
  add(static_cast<std::uint64_t>(text.size()));
  return add(text.data(), text.size());
}

std::string Sha256::hex() {
  if (impl_->finished) throw std::logic_error("Sha256::hex called twice");
  impl_->finished = true;
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_DigestFinal_ex(impl_->context, digest, &length) != 1) throw std::runtime_error("SHA-256 final failed");
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    out.push_back(digits[digest[i] >> 4]);
    out.push_back(digits[digest[i] & 15]);
  }
  return out;
}

std::string sha256_hex(const std::string& bytes) {
  Sha256 h;
  h.add(bytes.data(), bytes.size());
  return h.hex();
}

std::string sha256_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  Sha256 h;
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    h.add(buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error("cannot read " + path);
  return h.hex();
}

}  // namespace cohandle
