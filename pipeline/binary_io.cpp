#include "pipeline/binary_io.h"

#include <cstdio>

namespace rsp::pipeline {
using core::Error;
using core::ErrorCode;

bool host_is_little_endian() {
  const std::uint32_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

void ByteWriter::write_file(const std::string& path) const {
  RSP_ASSERT(host_is_little_endian(), "artifact formats assume a little-endian host");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error(ErrorCode::io, "cannot write " + path);
  bool ok = std::fwrite(buf_.data(), 1, buf_.size(), f) == buf_.size();
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) throw Error(ErrorCode::io, "write failed: " + path);
}

ByteReader::ByteReader(const std::string& path, std::string what) : path_(path), what_(std::move(what)) {
  RSP_ASSERT(host_is_little_endian(), "artifact formats assume a little-endian host");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(ErrorCode::io, "cannot open " + path);
  char chunk[1 << 16];
  std::size_t n;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) buf_.insert(buf_.end(), chunk, chunk + n);
  const bool read_error = std::ferror(f) != 0;
  std::fclose(f);
  if (read_error) throw Error(ErrorCode::io, "read failed: " + path);
}

void ByteReader::fail(const std::string& why) const {
  throw Error(ErrorCode::io, path_ + ": malformed " + what_ + ": " + why);
}

void ByteReader::expect_header(const char (&magic)[8], std::uint32_t format) {
  if (buf_.size() < 16 || std::memcmp(buf_.data(), magic, 8) != 0) fail("bad header");
  pos_ = 8;
  const auto version = get<std::uint32_t>("format version");
  if (version != format) {
    fail("unknown format version " + std::to_string(version) + " (this build reads " + std::to_string(format) + ")");
  }
  if (get<std::uint32_t>("reserved") != 0) fail("reserved header field is not 0");
}

void ByteReader::expect_end() const {
  if (pos_ != buf_.size()) fail(std::to_string(buf_.size() - pos_) + " trailing bytes");
}

}  // namespace rsp::pipeline
