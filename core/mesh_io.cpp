// Plain OBJ / OFF / PLY / STL parsers into polygon soups, then fan triangulation (see mesh_io.h
// for why OpenMesh's readers are not used).
#include "core/mesh_io.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "core/error.h"

namespace rsp::core {
namespace {

// Polygon soup as parsed from a file (vertex ids 0-based, not yet range-checked).
struct Soup {
  std::vector<double> xyz;         // 3 per vertex
  std::vector<int> poly_offsets{0};  // CSR offsets into poly_indices
  std::vector<int> poly_indices;
  int num_vertices() const { return static_cast<int>(xyz.size() / 3); }
  int num_polygons() const { return static_cast<int>(poly_offsets.size()) - 1; }
  void end_polygon() { poly_offsets.push_back(static_cast<int>(poly_indices.size())); }
};

[[noreturn]] void bad_data(const std::string& path, const std::string& what) {
  throw Error(ErrorCode::bad_input_data, path + ": " + what);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string read_file_bytes(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw Error(ErrorCode::missing_input, path + ": input mesh file does not exist");
  if (std::filesystem::is_directory(path, ec))
    throw Error(ErrorCode::missing_input, path + ": input mesh path is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCode::missing_input, path + ": cannot open input mesh file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(ErrorCode::missing_input, path + ": error while reading input mesh file");
  return ss.str();
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

// Splits a line into whitespace-separated tokens.
void split(const char* b, const char* e, std::vector<std::string>& out) {
  out.clear();
  while (b < e) {
    while (b < e && is_space(*b)) ++b;
    const char* s = b;
    while (b < e && !is_space(*b)) ++b;
    if (b > s) out.emplace_back(s, b);
  }
}

bool parse_double(const std::string& tok, double& out) {
  if (tok.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(tok.c_str(), &end);
  return end == tok.c_str() + tok.size();  // overflow to +-inf is kept (validation reports it)
}

bool parse_int64(const std::string& tok, long long& out) {
  if (tok.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtoll(tok.c_str(), &end, 10);
  return end == tok.c_str() + tok.size() && errno == 0;
}

int to_index(long long v, const std::string& path, const std::string& where) {
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    bad_data(path, "vertex index " + std::to_string(v) + " " + where + " does not fit in 32 bits");
  return static_cast<int>(v);
}

// Iterates over the lines of a buffer, with 1-based line numbers.
class LineReader {
 public:
  explicit LineReader(const std::string& data, size_t start = 0) : data_(data), pos_(start) {}
  bool next(const char*& b, const char*& e) {
    if (pos_ >= data_.size()) return false;
    size_t nl = data_.find('\n', pos_);
    if (nl == std::string::npos) nl = data_.size();
    b = data_.data() + pos_;
    e = data_.data() + nl;
    pos_ = nl + 1;
    ++line_;
    return true;
  }
  int line() const { return line_; }

 private:
  const std::string& data_;
  size_t pos_;
  int line_ = 0;
};

// ---------------------------------------------------------------------------------------- OBJ
Soup parse_obj(const std::string& path, const std::string& data, ReadReport& rep) {
  Soup soup;
  LineReader lines(data);
  const char* b;
  const char* e;
  std::vector<std::string> tok;
  int declared = 0;
  while (lines.next(b, e)) {
    while (b < e && is_space(*b)) ++b;
    if (b == e || *b == '#') continue;
    if (e - b < 2 || !is_space(b[1]) || (b[0] != 'v' && b[0] != 'f')) continue;  // vt, vn, g, o, l, s, usemtl...
    split(b, e, tok);
    const std::string at_line = "on line " + std::to_string(lines.line());
    if (tok[0] == "v") {
      if (tok.size() < 4) bad_data(path, "vertex " + at_line + " has fewer than 3 coordinates");
      for (int k = 1; k <= 3; ++k) {
        double x;
        if (!parse_double(tok[k], x))
          bad_data(path, "cannot parse vertex coordinate '" + tok[k] + "' " + at_line);
        soup.xyz.push_back(x);
      }
    } else {  // "f"
      ++declared;
      const int nv = soup.num_vertices();
      for (size_t k = 1; k < tok.size(); ++k) {
        const std::string id = tok[k].substr(0, tok[k].find('/'));
        long long v;
        if (!parse_int64(id, v))
          bad_data(path, "cannot parse face vertex index '" + tok[k] + "' " + at_line);
        if (v == 0) bad_data(path, "face vertex index 0 " + at_line + " (OBJ indices start at 1)");
        const long long zero_based = v > 0 ? v - 1 : nv + v;  // negative: relative to the last vertex
        soup.poly_indices.push_back(to_index(zero_based, path, at_line));
      }
      const int n = static_cast<int>(tok.size()) - 1;
      if (n < 3)
        bad_data(path, "face " + std::to_string(declared - 1) + " " + at_line + " has " +
                           std::to_string(n) + " vertices (at least 3 required)");
      soup.end_polygon();
    }
  }
  rep.faces_in_file = declared;
  return soup;
}

// ---------------------------------------------------------------------------------------- OFF
Soup parse_off(const std::string& path, const std::string& data, ReadReport& rep) {
  Soup soup;
  LineReader lines(data);
  const char* b;
  const char* e;
  std::vector<std::string> tok;
  // Next non-empty, non-comment line as tokens (comments after '#' stripped).
  auto next_tokens = [&]() -> bool {
    while (lines.next(b, e)) {
      const char* hash = static_cast<const char*>(std::memchr(b, '#', static_cast<size_t>(e - b)));
      split(b, hash ? hash : e, tok);
      if (!tok.empty()) return true;
    }
    return false;
  };
  if (!next_tokens()) bad_data(path, "empty OFF file");
  std::string head = tok[0];
  if (head.size() < 3 || head.compare(head.size() - 3, 3, "OFF") != 0)
    bad_data(path, "OFF file does not start with an 'OFF' header (found '" + head + "')");
  if (head.find('4') != std::string::npos || head.find('n') != std::string::npos)
    bad_data(path, "OFF variant '" + head + "' (not 3D) is not supported");
  std::vector<std::string> counts(tok.begin() + 1, tok.end());
  if (counts.empty()) {
    if (!next_tokens()) bad_data(path, "OFF file ends before the vertex/face counts");
    if (tok[0] == "BINARY") bad_data(path, "binary OFF is not supported (use ascii OFF, OBJ or PLY)");
    counts = tok;
  }
  long long nv = 0, nf = 0;
  if (counts.size() < 2 || !parse_int64(counts[0], nv) || !parse_int64(counts[1], nf) || nv < 0 || nf < 0)
    bad_data(path, "cannot parse the OFF vertex/face counts");
  rep.faces_in_file = static_cast<int>(nf);
  soup.xyz.reserve(static_cast<size_t>(3 * nv));
  for (long long i = 0; i < nv; ++i) {
    if (!next_tokens())
      bad_data(path, "OFF file ends after " + std::to_string(i) + " of " + std::to_string(nv) +
                         " vertices (file truncated?)");
    if (tok.size() < 3) bad_data(path, "OFF vertex " + std::to_string(i) + " (line " +
                                           std::to_string(lines.line()) + ") has fewer than 3 coordinates");
    for (int k = 0; k < 3; ++k) {
      double x;
      if (!parse_double(tok[k], x))
        bad_data(path, "cannot parse vertex coordinate '" + tok[k] + "' on line " + std::to_string(lines.line()));
      soup.xyz.push_back(x);
    }
  }
  for (long long f = 0; f < nf; ++f) {
    if (!next_tokens()) break;  // truncated: reported by the face-count comparison
    const std::string at_line = "on line " + std::to_string(lines.line());
    long long n;
    if (!parse_int64(tok[0], n) || n < 0) bad_data(path, "cannot parse face vertex count " + at_line);
    if (n < 3) bad_data(path, "face " + std::to_string(f) + " " + at_line + " has " + std::to_string(n) +
                                  " vertices (at least 3 required)");
    if (static_cast<long long>(tok.size()) < n + 1)
      bad_data(path, "face " + std::to_string(f) + " " + at_line + " lists fewer than " + std::to_string(n) +
                         " vertex indices");
    for (long long k = 1; k <= n; ++k) {
      long long v;
      if (!parse_int64(tok[k], v)) bad_data(path, "cannot parse face vertex index '" + tok[k] + "' " + at_line);
      soup.poly_indices.push_back(to_index(v, path, at_line));
    }
    soup.end_polygon();
  }
  return soup;
}

// ---------------------------------------------------------------------------------------- PLY
enum class PlyType { i8, u8, i16, u16, i32, u32, f32, f64 };

bool ply_type(const std::string& s, PlyType& t) {
  static const std::pair<const char*, PlyType> names[] = {
      {"char", PlyType::i8},    {"int8", PlyType::i8},     {"uchar", PlyType::u8},   {"uint8", PlyType::u8},
      {"short", PlyType::i16},  {"int16", PlyType::i16},   {"ushort", PlyType::u16}, {"uint16", PlyType::u16},
      {"int", PlyType::i32},    {"int32", PlyType::i32},   {"uint", PlyType::u32},   {"uint32", PlyType::u32},
      {"float", PlyType::f32},  {"float32", PlyType::f32}, {"double", PlyType::f64}, {"float64", PlyType::f64}};
  for (const auto& [n, ty] : names)
    if (s == n) { t = ty; return true; }
  return false;
}

size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::i8: case PlyType::u8: return 1;
    case PlyType::i16: case PlyType::u16: return 2;
    case PlyType::i32: case PlyType::u32: case PlyType::f32: return 4;
    case PlyType::f64: return 8;
  }
  return 0;
}

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::u8;
  PlyType type = PlyType::f32;
};
struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> props;
};

bool host_is_little_endian() {
  const uint16_t one = 1;
  unsigned char c;
  std::memcpy(&c, &one, 1);
  return c == 1;
}

// Reads values either from ascii tokens or from binary bytes; returns false at end of data.
class PlyValueReader {
 public:
  PlyValueReader(const std::string& data, size_t pos, int format) : data_(data), pos_(pos), format_(format) {}
  bool read(PlyType t, double& out) {
    if (format_ == 0) return read_ascii(out);
    const size_t n = ply_size(t);
    if (pos_ + n > data_.size()) return false;
    unsigned char buf[8];
    std::memcpy(buf, data_.data() + pos_, n);
    pos_ += n;
    const bool file_le = format_ == 1;
    if (file_le != host_is_little_endian()) std::reverse(buf, buf + n);
    switch (t) {
      case PlyType::i8: { int8_t v; std::memcpy(&v, buf, 1); out = v; break; }
      case PlyType::u8: { uint8_t v; std::memcpy(&v, buf, 1); out = v; break; }
      case PlyType::i16: { int16_t v; std::memcpy(&v, buf, 2); out = v; break; }
      case PlyType::u16: { uint16_t v; std::memcpy(&v, buf, 2); out = v; break; }
      case PlyType::i32: { int32_t v; std::memcpy(&v, buf, 4); out = v; break; }
      case PlyType::u32: { uint32_t v; std::memcpy(&v, buf, 4); out = v; break; }
      case PlyType::f32: { float v; std::memcpy(&v, buf, 4); out = v; break; }
      case PlyType::f64: { double v; std::memcpy(&v, buf, 8); out = v; break; }
    }
    return true;
  }
  bool bad_token() const { return bad_token_; }
  const std::string& last_token() const { return token_; }

 private:
  bool read_ascii(double& out) {
    while (pos_ < data_.size() && is_space(data_[pos_])) ++pos_;
    if (pos_ >= data_.size()) return false;
    const size_t s = pos_;
    while (pos_ < data_.size() && !is_space(data_[pos_])) ++pos_;
    token_.assign(data_, s, pos_ - s);
    if (!parse_double(token_, out)) { bad_token_ = true; return false; }
    return true;
  }
  const std::string& data_;
  size_t pos_;
  int format_;  // 0 ascii, 1 binary little endian, 2 binary big endian
  bool bad_token_ = false;
  std::string token_;
};

Soup parse_ply(const std::string& path, const std::string& data, ReadReport& rep) {
  LineReader lines(data);
  const char* b;
  const char* e;
  std::vector<std::string> tok;
  if (!lines.next(b, e)) bad_data(path, "empty PLY file");
  split(b, e, tok);
  if (tok.size() != 1 || tok[0] != "ply") bad_data(path, "PLY file does not start with 'ply'");
  int format = -1;
  std::vector<PlyElement> elements;
  bool header_done = false;
  size_t body = 0;
  while (lines.next(b, e)) {
    split(b, e, tok);
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    const std::string at_line = " (header line " + std::to_string(lines.line()) + ")";
    if (tok[0] == "format") {
      if (tok.size() < 2) bad_data(path, "PLY format line without a format" + at_line);
      if (tok[1] == "ascii") format = 0;
      else if (tok[1] == "binary_little_endian") format = 1;
      else if (tok[1] == "binary_big_endian") format = 2;
      else bad_data(path, "unknown PLY format '" + tok[1] + "'" + at_line);
    } else if (tok[0] == "element") {
      long long n;
      if (tok.size() < 3 || !parse_int64(tok[2], n) || n < 0) bad_data(path, "bad PLY element line" + at_line);
      elements.push_back({tok[1], n, {}});
    } else if (tok[0] == "property") {
      if (elements.empty()) bad_data(path, "PLY property before any element" + at_line);
      PlyProperty p;
      bool ok;
      if (tok.size() >= 2 && tok[1] == "list") {
        ok = tok.size() >= 5 && ply_type(tok[2], p.count_type) && ply_type(tok[3], p.type);
        p.is_list = true;
        if (ok) p.name = tok[4];
      } else {
        ok = tok.size() >= 3 && ply_type(tok[1], p.type);
        if (ok) p.name = tok[2];
      }
      if (!ok) bad_data(path, "bad PLY property line" + at_line);
      elements.back().props.push_back(p);
    } else if (tok[0] == "end_header") {
      header_done = true;
      body = static_cast<size_t>(e - data.data()) + 1;
      break;
    } else {
      bad_data(path, "unknown PLY header keyword '" + tok[0] + "'" + at_line);
    }
  }
  if (!header_done) bad_data(path, "PLY header has no 'end_header'");
  if (format < 0) bad_data(path, "PLY header has no 'format' line");

  Soup soup;
  PlyValueReader in(data, std::min(body, data.size()), format);
  bool have_vertices = false, have_faces = false;
  for (const PlyElement& el : elements) {
    const bool is_vertex = el.name == "vertex";
    const bool is_face = el.name == "face";
    int ix = -1, iy = -1, iz = -1, iface = -1;
    for (size_t k = 0; k < el.props.size(); ++k) {
      const std::string& n = el.props[k].name;
      if (is_vertex && !el.props[k].is_list) {
        if (n == "x") ix = static_cast<int>(k);
        if (n == "y") iy = static_cast<int>(k);
        if (n == "z") iz = static_cast<int>(k);
      }
      if (is_face && el.props[k].is_list && (n == "vertex_indices" || n == "vertex_index")) iface = static_cast<int>(k);
    }
    if (is_vertex) {
      if (ix < 0 || iy < 0 || iz < 0) bad_data(path, "PLY vertex element lacks x, y or z");
      have_vertices = true;
      soup.xyz.assign(static_cast<size_t>(3 * el.count), 0.0);
    }
    if (is_face) {
      if (iface < 0) bad_data(path, "PLY face element lacks a 'vertex_indices' list property");
      have_faces = true;
      rep.faces_in_file = static_cast<int>(el.count);
    }
    for (long long i = 0; i < el.count; ++i) {
      bool complete = true;
      for (size_t k = 0; k < el.props.size() && complete; ++k) {
        const PlyProperty& p = el.props[k];
        double v = 0;
        if (!p.is_list) {
          complete = in.read(p.type, v);
          if (complete && is_vertex) {
            if (static_cast<int>(k) == ix) soup.xyz[3 * i + 0] = v;
            if (static_cast<int>(k) == iy) soup.xyz[3 * i + 1] = v;
            if (static_cast<int>(k) == iz) soup.xyz[3 * i + 2] = v;
          }
          continue;
        }
        double cnt = 0;
        complete = in.read(p.count_type, cnt);
        if (!complete) break;
        if (cnt < 0 || cnt != std::floor(cnt)) bad_data(path, "bad PLY list length in element '" + el.name + "'");
        const long long n = static_cast<long long>(cnt);
        const bool indices = is_face && static_cast<int>(k) == iface;
        if (indices && n < 3)
          bad_data(path, "face " + std::to_string(i) + " has " + std::to_string(n) + " vertices (at least 3 required)");
        const size_t before = soup.poly_indices.size();
        for (long long j = 0; j < n && complete; ++j) {
          complete = in.read(p.type, v);
          if (complete && indices) {
            if (v != std::floor(v)) bad_data(path, "non-integer vertex index in PLY face " + std::to_string(i));
            soup.poly_indices.push_back(to_index(static_cast<long long>(v), path, "in PLY face " + std::to_string(i)));
          }
        }
        if (indices) {
          if (complete) soup.end_polygon();
          else soup.poly_indices.resize(before);
        }
      }
      if (in.bad_token()) bad_data(path, "cannot parse PLY value '" + in.last_token() + "'");
      if (!complete) {
        if (is_face) break;  // truncated: reported by the face-count comparison
        if (is_vertex)
          bad_data(path, "PLY file ends after " + std::to_string(i) + " of " + std::to_string(el.count) +
                             " vertices (file truncated?)");
        bad_data(path, "PLY file ends inside element '" + el.name + "' (file truncated?)");
      }
    }
    if (is_face) break;  // later elements (edges, materials) are not needed
  }
  if (!have_vertices) bad_data(path, "PLY file has no 'vertex' element");
  if (!have_faces) rep.faces_in_file = 0;
  return soup;
}

// ---------------------------------------------------------------------------------------- STL
// Corner positions of an STL triangle soup, one polygon per facet; welded afterwards.
Soup parse_stl(const std::string& path, const std::string& data, ReadReport& rep) {
  Soup soup;
  auto add_corner = [&](double x, double y, double z) {
    soup.xyz.push_back(x);
    soup.xyz.push_back(y);
    soup.xyz.push_back(z);
    soup.poly_indices.push_back(soup.num_vertices() - 1);
  };
  size_t first = 0;
  while (first < data.size() && is_space(data[first])) ++first;
  const bool starts_solid = data.compare(first, 5, "solid") == 0;
  uint32_t declared = 0;
  if (data.size() >= 84) {
    unsigned char buf[4];
    std::memcpy(buf, data.data() + 80, 4);
    declared = static_cast<uint32_t>(buf[0]) | static_cast<uint32_t>(buf[1]) << 8 |
               static_cast<uint32_t>(buf[2]) << 16 | static_cast<uint32_t>(buf[3]) << 24;
  }
  const bool exact_binary_size = data.size() >= 84 && data.size() == 84 + 50ull * declared;
  // Binary files often start with "solid" too: text STL has no control bytes after the header.
  const bool has_binary_bytes =
      data.size() >= 84 && std::any_of(data.begin() + 84, data.end(), [](char ch) {
        const unsigned char u = static_cast<unsigned char>(ch);
        return u < 9 || (u > 13 && u < 32) || u > 126;
      });
  if (exact_binary_size || (data.size() >= 84 && (!starts_solid || has_binary_bytes))) {
    rep.format = "stl";
    rep.faces_in_file = static_cast<int>(std::min<uint64_t>(declared, std::numeric_limits<int>::max()));
    const uint64_t available = (data.size() - 84) / 50;
    const uint64_t n = std::min<uint64_t>(declared, available);
    const bool le = host_is_little_endian();
    for (uint64_t f = 0; f < n; ++f) {
      const char* rec = data.data() + 84 + 50 * f + 12;  // skip the normal
      for (int c = 0; c < 3; ++c) {
        float p[3];
        for (int k = 0; k < 3; ++k) {
          unsigned char buf[4];
          std::memcpy(buf, rec + 12 * c + 4 * k, 4);
          if (!le) std::reverse(buf, buf + 4);
          std::memcpy(&p[k], buf, 4);
        }
        add_corner(p[0], p[1], p[2]);
      }
      soup.end_polygon();
    }
    return soup;
  }
  if (!starts_solid) bad_data(path, "file is neither ascii STL (no 'solid') nor binary STL (shorter than 84 bytes)");
  // ascii: solid name / facet normal nx ny nz / outer loop / vertex x y z (x3) / endloop / endfacet
  std::vector<std::string> tok;
  split(data.data(), data.data() + data.size(), tok);
  int facets = 0;
  bool in_facet = false;
  int corners = 0;
  for (size_t i = 0; i < tok.size(); ++i) {
    const std::string t = lower(tok[i]);
    if (t == "facet") {
      ++facets;
      in_facet = true;
      corners = 0;
    } else if (t == "vertex" && in_facet) {
      double p[3];
      if (i + 3 >= tok.size() || !parse_double(tok[i + 1], p[0]) || !parse_double(tok[i + 2], p[1]) ||
          !parse_double(tok[i + 3], p[2]))
        bad_data(path, "cannot parse the coordinates of a vertex of STL facet " + std::to_string(facets - 1));
      add_corner(p[0], p[1], p[2]);
      ++corners;
      i += 3;
    } else if (t == "endfacet" && in_facet) {
      if (corners < 3)
        bad_data(path, "STL facet " + std::to_string(facets - 1) + " has " + std::to_string(corners) + " vertices");
      soup.end_polygon();
      in_facet = false;
    }
  }
  if (in_facet) soup.poly_indices.resize(soup.poly_offsets.back());  // unfinished last facet
  soup.xyz.resize(3 * static_cast<size_t>(soup.poly_offsets.back()));
  rep.faces_in_file = facets;
  return soup;
}

// Merges STL corners closer than tol (Euclidean) into their first-seen representative.
void weld_vertices(Soup& soup, double relative, ReadReport& rep) {
  const int n = soup.num_vertices();
  if (n == 0) return;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], soup.xyz[3 * i + k]);
      hi[k] = std::max(hi[k], soup.xyz[3 * i + k]);
    }
  const double diag = (hi - lo).norm();
  const double tol = relative * diag;
  const bool exact = !(tol > 0) || !std::isfinite(tol);
  const double cell = exact ? 1.0 : tol;
  struct Key {
    long long x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      return std::hash<long long>()(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
    }
  };
  std::unordered_map<Key, std::vector<int>, KeyHash> grid;
  std::unordered_map<Key, int, KeyHash> exact_map;
  std::vector<int> remap(n);
  std::vector<double> out;
  out.reserve(soup.xyz.size() / 4);
  auto key_of = [&](const double* p) {
    if (exact) {  // bitwise-equal coordinates only
      long long k[3];
      for (int j = 0; j < 3; ++j) std::memcpy(&k[j], &p[j], 8);
      return Key{k[0], k[1], k[2]};
    }
    return Key{static_cast<long long>(std::floor((p[0] - lo[0]) / cell)),
               static_cast<long long>(std::floor((p[1] - lo[1]) / cell)),
               static_cast<long long>(std::floor((p[2] - lo[2]) / cell))};
  };
  for (int i = 0; i < n; ++i) {
    const double* p = &soup.xyz[3 * i];
    const Key k = key_of(p);
    int found = -1;
    if (exact) {
      auto it = exact_map.find(k);
      if (it != exact_map.end()) found = it->second;
    } else {
      for (long long dx = -1; dx <= 1; ++dx)
        for (long long dy = -1; dy <= 1; ++dy)
          for (long long dz = -1; dz <= 1; ++dz) {
            auto it = grid.find(Key{k.x + dx, k.y + dy, k.z + dz});
            if (it == grid.end()) continue;
            for (int cand : it->second) {
              const double* q = &out[3 * cand];
              const double d2 = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                (p[2] - q[2]) * (p[2] - q[2]);
              if (d2 <= tol * tol && (found < 0 || cand < found)) found = cand;
            }
          }
    }
    if (found < 0) {
      found = static_cast<int>(out.size() / 3);
      out.insert(out.end(), p, p + 3);
      if (exact) exact_map.emplace(k, found);
      else grid[k].push_back(found);
    }
    remap[i] = found;
  }
  for (int& v : soup.poly_indices) v = remap[v];
  rep.vertices_welded = n - static_cast<int>(out.size() / 3);
  soup.xyz.swap(out);
}

Mesh soup_to_mesh(const Soup& soup, ReadReport& rep) {
  Mesh mesh;
  const int nv = soup.num_vertices();
  mesh.vertices.resize(nv, 3);
  for (int i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) mesh.vertices(i, k) = soup.xyz[3 * i + k];
  size_t num_tris = 0;
  for (int p = 0; p < soup.num_polygons(); ++p) num_tris += soup.poly_offsets[p + 1] - soup.poly_offsets[p] - 2;
  mesh.triangles.resize(static_cast<Eigen::Index>(num_tris), 3);
  Eigen::Index t = 0;
  for (int p = 0; p < soup.num_polygons(); ++p) {
    const int b = soup.poly_offsets[p], n = soup.poly_offsets[p + 1] - b;
    if (n > 3) ++rep.polygons_triangulated;
    for (int k = 1; k + 1 < n; ++k, ++t) {  // fan from the polygon's first vertex
      mesh.triangles(t, 0) = soup.poly_indices[b];
      mesh.triangles(t, 1) = soup.poly_indices[b + k];
      mesh.triangles(t, 2) = soup.poly_indices[b + k + 1];
    }
  }
  return mesh;
}

class File {
 public:
  explicit File(const std::string& path, const char* mode) : path_(path), f_(std::fopen(path.c_str(), mode)) {
    if (!f_) throw Error(ErrorCode::io, path + ": cannot open for writing: " + std::strerror(errno));
  }
  ~File() { if (f_) std::fclose(f_); }
  void write(const void* data, size_t n) {
    if (n && std::fwrite(data, 1, n, f_) != n) throw Error(ErrorCode::io, path_ + ": write failed");
  }
  void close() {
    const int rc = std::fclose(f_);
    f_ = nullptr;
    if (rc != 0) throw Error(ErrorCode::io, path_ + ": write failed on close");
  }

 private:
  std::string path_;
  std::FILE* f_;
};

}  // namespace

Mesh read_mesh(const std::string& path, ReadReport* report, const ReadOptions& options) {
  ReadReport local;
  ReadReport& rep = report ? *report : local;
  rep = ReadReport{};
  const std::string data = read_file_bytes(path);  // missing/unreadable first, then the format
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  Soup soup;
  if (ext == ".obj") {
    rep.format = "obj";
    soup = parse_obj(path, data, rep);
  } else if (ext == ".off") {
    rep.format = "off";
    soup = parse_off(path, data, rep);
  } else if (ext == ".ply") {
    rep.format = "ply";
    soup = parse_ply(path, data, rep);
  } else if (ext == ".stl") {
    rep.format = "stl";
    soup = parse_stl(path, data, rep);
  } else {
    throw Error(ErrorCode::bad_input_data,
                path + ": unsupported mesh format '" + (ext.empty() ? std::string("(no extension)") : ext) +
                    "' (supported: .obj, .off, .ply, .stl)");
  }
  rep.faces_read = soup.num_polygons();
  if (rep.faces_read != rep.faces_in_file) {
    const int missing = rep.faces_in_file - rep.faces_read;
    bad_data(path, std::to_string(missing) + " of " + std::to_string(rep.faces_in_file) +
                       " faces declared in the " + rep.format + " file could not be read (only " +
                       std::to_string(rep.faces_read) + " parsed; file truncated or malformed)");
  }
  if (rep.format == "stl") {
    weld_vertices(soup, options.stl_weld_relative, rep);
    rep.warnings.push_back("STL: welded " + std::to_string(rep.vertices_welded) + " duplicate corner vertices into " +
                           std::to_string(soup.num_vertices()) + " vertices");
  }
  Mesh mesh = soup_to_mesh(soup, rep);
  if (rep.polygons_triangulated > 0)
    rep.warnings.push_back("fan-triangulated " + std::to_string(rep.polygons_triangulated) +
                           " polygons with more than 3 vertices into " + std::to_string(mesh.num_faces()) +
                           " triangles in total");
  return mesh;
}

void write_obj(const std::string& path, const Mesh& mesh) {
  File f(path, "wb");
  std::string buf;
  buf.reserve(1 << 16);
  char line[128];
  auto flush_if_big = [&]() {
    if (buf.size() > (1 << 16) - 128) { f.write(buf.data(), buf.size()); buf.clear(); }
  };
  for (int i = 0; i < mesh.num_vertices(); ++i) {
    const int n = std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", mesh.vertices(i, 0),
                                mesh.vertices(i, 1), mesh.vertices(i, 2));
    buf.append(line, static_cast<size_t>(n));
    flush_if_big();
  }
  for (int t = 0; t < mesh.num_faces(); ++t) {
    const int n = std::snprintf(line, sizeof line, "f %d %d %d\n", mesh.triangles(t, 0) + 1,
                                mesh.triangles(t, 1) + 1, mesh.triangles(t, 2) + 1);
    buf.append(line, static_cast<size_t>(n));
    flush_if_big();
  }
  f.write(buf.data(), buf.size());
  f.close();
}

void write_ply(const std::string& path, const Mesh& mesh) {
  File f(path, "wb");
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment rsp-remesh\nelement vertex " +
                       std::to_string(mesh.num_vertices()) +
                       "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                       std::to_string(mesh.num_faces()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const bool le = host_is_little_endian();
  std::string body;
  body.reserve(static_cast<size_t>(24 * mesh.num_vertices() + 13 * mesh.num_faces()));
  auto put = [&](const void* p, size_t n) {
    unsigned char buf[8];
    std::memcpy(buf, p, n);
    if (!le) std::reverse(buf, buf + n);
    body.append(reinterpret_cast<const char*>(buf), n);
  };
  for (int i = 0; i < mesh.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double v = mesh.vertices(i, k);
      put(&v, 8);
    }
  for (int t = 0; t < mesh.num_faces(); ++t) {
    const unsigned char three = 3;
    put(&three, 1);
    for (int k = 0; k < 3; ++k) {
      const int32_t v = mesh.triangles(t, k);
      put(&v, 4);
    }
  }
  f.write(header.data(), header.size());
  f.write(body.data(), body.size());
  f.close();
}

}  // namespace rsp::core
