// Little-endian binary buffers for artifact files: a writer, and a strict reader whose every read is
// bounds-checked (truncated or malformed content throws Error(io) naming the file and the field).
// Layout of every artifact file: 8-byte magic | u32 format version | u32 0 | fields.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"

namespace rsp::pipeline {

bool host_is_little_endian();

class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_arithmetic_v<T>, "plain numbers only");
    const char* p = reinterpret_cast<const char*>(&v);
    buf_.insert(buf_.end(), p, p + sizeof(T));
  }
  void put_header(const char (&magic)[8], std::uint32_t format) {
    buf_.insert(buf_.end(), magic, magic + 8);
    put(format);
    put(std::uint32_t(0));
  }
  // i64 count, then the elements stored as S (e.g. char flags as u8).
  template <class S, class T>
  void put_vector(const std::vector<T>& v) {
    put(std::int64_t(v.size()));
    for (const T& x : v) put(static_cast<S>(x));
  }
  const std::vector<char>& bytes() const { return buf_; }
  // Writes the buffer to `path`; throws Error(io).
  void write_file(const std::string& path) const;

 private:
  std::vector<char> buf_;
};

class ByteReader {
 public:
  // Reads the whole file; throws Error(io) if it cannot be opened.
  ByteReader(const std::string& path, std::string what);

  [[noreturn]] void fail(const std::string& why) const;
  // Checks magic and format version.
  void expect_header(const char (&magic)[8], std::uint32_t format);
  template <class T>
  T get(const char* field) {
    static_assert(std::is_arithmetic_v<T>, "plain numbers only");
    if (buf_.size() - pos_ < sizeof(T)) fail(std::string("truncated at ") + field);
    T v;
    std::memcpy(&v, buf_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // i64 count (checked against the bytes left), then elements stored as S converted to T.
  template <class S, class T>
  std::vector<T> get_vector(const char* field) {
    const auto n = get<std::int64_t>(field);
    if (n < 0 || std::uint64_t(n) > (buf_.size() - pos_) / sizeof(S)) {
      fail(std::string("bad length of ") + field);
    }
    std::vector<T> v(static_cast<std::size_t>(n));
    for (auto& x : v) x = static_cast<T>(get<S>(field));
    return v;
  }
  // Throws unless every byte was consumed.
  void expect_end() const;

 private:
  std::vector<char> buf_;
  std::size_t pos_ = 0;
  std::string path_, what_;
};

}  // namespace rsp::pipeline
