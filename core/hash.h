// Content hashing for the artifact cache: SHA-256 (FIPS 180-4), hex digests of bytes, strings, files.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace rsp::core {

// Incremental SHA-256. Usage: Sha256 h; h.update(a); h.update(b); std::string hex = h.hex_digest();
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  std::array<std::uint8_t, 32> digest();  // finalizes; the object must not be updated afterwards
  std::string hex_digest();               // 64 lowercase hex characters; finalizes

 private:
  void compress(const std::uint8_t* block);
  std::array<std::uint32_t, 8> state_;
  std::array<std::uint8_t, 64> buffer_;
  std::size_t buffer_size_ = 0;
  std::uint64_t total_bytes_ = 0;
  bool finalized_ = false;
};

std::string sha256_hex(const void* data, std::size_t size);
std::string sha256_hex(std::string_view bytes);
// Hashes a file's content; throws Error(missing_input) if it cannot be opened, Error(io) on read errors.
std::string sha256_file_hex(const std::string& path);

}  // namespace rsp::core
