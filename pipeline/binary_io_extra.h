// Helpers on top of pipeline/binary_io.h for the later artifacts: 2D point arrays, 0/1 flag arrays,
// strings and length checks, all strict (a malformed file throws Error(io) naming the field).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "pipeline/binary_io.h"

namespace rsp::pipeline {

// Stored as a flat f64 array: i64 2n, then x0 y0 x1 y1 ...
inline void put_points2(ByteWriter& w, const std::vector<Eigen::Vector2d>& v) {
  w.put(std::int64_t(2 * v.size()));
  for (const auto& p : v) {
    w.put(double(p.x()));
    w.put(double(p.y()));
  }
}

inline std::vector<Eigen::Vector2d> get_points2(ByteReader& r, const char* field) {
  const std::vector<double> flat = r.get_vector<double, double>(field);
  if (flat.size() % 2 != 0) r.fail(std::string(field) + " has an odd number of coordinates");
  std::vector<Eigen::Vector2d> v(flat.size() / 2);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Eigen::Vector2d(flat[2 * i], flat[2 * i + 1]);
  return v;
}

inline void put_string(ByteWriter& w, const std::string& s) {
  w.put_vector<std::uint8_t>(std::vector<char>(s.begin(), s.end()));
}

inline std::string get_string(ByteReader& r, const char* field) {
  const auto bytes = r.get_vector<std::uint8_t, char>(field);
  return std::string(bytes.begin(), bytes.end());
}

inline std::vector<char> get_flags(ByteReader& r, const char* field) {
  auto v = r.get_vector<std::uint8_t, char>(field);
  for (char c : v) {
    if (c != 0 && c != 1) r.fail(std::string(field) + " holds a value other than 0 or 1");
  }
  return v;
}

template <class T>
void expect_size(ByteReader& r, const std::vector<T>& v, std::size_t n, const char* field) {
  if (v.size() != n) r.fail(std::string(field) + " has the wrong length");
}

template <class T>
void expect_each_in(ByteReader& r, const std::vector<T>& v, long long lo, long long hi, const char* field) {
  for (const T& x : v) {
    if (static_cast<long long>(x) < lo || static_cast<long long>(x) > hi) r.fail(std::string(field) + " value out of range");
  }
}

}  // namespace rsp::pipeline
