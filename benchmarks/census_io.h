// Binary vectors of the census programs' cached rsp solutions (--save / --load): a long count,
// then the doubles. Shared by param_census, quantize_census and bench_quantize.
#pragma once
#include <fstream>
#include <vector>

namespace rsp::bench {

inline void write_vec(std::ofstream& out, const std::vector<double>& v) {
  const long n = static_cast<long>(v.size());
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(double)));
}

// False when the stream fails or the stored count differs from `expected`.
inline bool read_vec(std::ifstream& in, std::vector<double>& v, size_t expected) {
  long n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!in || n != static_cast<long>(expected)) return false;
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(double)));
  return static_cast<bool>(in);
}

}  // namespace rsp::bench
