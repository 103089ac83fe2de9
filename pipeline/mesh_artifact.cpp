#include "pipeline/mesh_artifact.h"

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "core/error.h"
#include "core/mesh_io.h"
#include "pipeline/output_file.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;
using core::Error;
using core::ErrorCode;

namespace {

constexpr char kMagic[8] = {'R', 'S', 'P', 'M', 'E', 'S', 'H', '\0'};
constexpr std::uint32_t kFormat = 1;
constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8 + 8 + 4 * 8;

bool little_endian() {
  const std::uint32_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

template <class T>
void put(std::vector<char>& buf, const T& v) {
  const char* p = reinterpret_cast<const char*>(&v);
  buf.insert(buf.end(), p, p + sizeof(T));
}

template <class T>
T get(const std::vector<char>& buf, std::size_t& pos) {
  T v;
  std::memcpy(&v, buf.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}

}  // namespace

void write_mesh_artifact_file(const std::string& path, const MeshArtifact& a) {
  RSP_ASSERT(little_endian(), "mesh artifact format assumes a little-endian host");
  const std::int64_t nv = a.mesh.vertices.rows(), nf = a.mesh.triangles.rows();
  std::vector<char> buf;
  buf.reserve(kHeaderBytes + std::size_t(nv) * 24 + std::size_t(nf) * 12);
  buf.insert(buf.end(), kMagic, kMagic + 8);
  put(buf, kFormat);
  put(buf, std::uint32_t(0));
  put(buf, nv);
  put(buf, nf);
  for (int k = 0; k < 3; ++k) put(buf, double(a.transform.translation[k]));
  put(buf, double(a.transform.scale));
  for (std::int64_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) put(buf, double(a.mesh.vertices(i, k)));
  for (std::int64_t i = 0; i < nf; ++i)
    for (int k = 0; k < 3; ++k) put(buf, std::int32_t(a.mesh.triangles(i, k)));
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw Error(ErrorCode::io, "cannot write " + path);
  bool ok = std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) throw Error(ErrorCode::io, "write failed: " + path);
}

MeshArtifact read_mesh_artifact_file(const std::string& path) {
  RSP_ASSERT(little_endian(), "mesh artifact format assumes a little-endian host");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(ErrorCode::io, "cannot open " + path);
  std::vector<char> buf;
  char chunk[1 << 16];
  std::size_t n;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) buf.insert(buf.end(), chunk, chunk + n);
  std::fclose(f);
  auto bad = [&](const std::string& why) { throw Error(ErrorCode::io, path + ": malformed mesh artifact: " + why); };
  if (buf.size() < kHeaderBytes || std::memcmp(buf.data(), kMagic, 8) != 0) bad("bad header");
  std::size_t pos = 8;
  if (get<std::uint32_t>(buf, pos) != kFormat) bad("unknown format version");
  get<std::uint32_t>(buf, pos);
  const auto nv = get<std::int64_t>(buf, pos);
  const auto nf = get<std::int64_t>(buf, pos);
  if (nv < 0 || nf < 0 || nv > (1LL << 31) || nf > (1LL << 31)) bad("bad counts");
  if (buf.size() != kHeaderBytes + std::size_t(nv) * 24 + std::size_t(nf) * 12) bad("size does not match counts");
  MeshArtifact a;
  for (int k = 0; k < 3; ++k) a.transform.translation[k] = get<double>(buf, pos);
  a.transform.scale = get<double>(buf, pos);
  a.mesh.vertices.resize(nv, 3);
  a.mesh.triangles.resize(nf, 3);
  for (std::int64_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) a.mesh.vertices(i, k) = get<double>(buf, pos);
  for (std::int64_t i = 0; i < nf; ++i) {
    for (int k = 0; k < 3; ++k) {
      std::int32_t v = get<std::int32_t>(buf, pos);
      if (v < 0 || v >= nv) bad("vertex id out of range");
      a.mesh.triangles(i, k) = v;
    }
  }
  return a;
}

void write_mesh_in_user_units(const std::string& path, const MeshArtifact& a) {
  core::Mesh user = a.mesh;
  for (int i = 0; i < user.num_vertices(); ++i) {
    core::Vec3 x = a.mesh.vertices.row(i).transpose();
    user.vertices.row(i) = a.transform.to_user(x).transpose();
  }
  write_output_file(path, [&](const std::string& tmp, const std::string& ext) {
    if (ext == ".obj")
      core::write_obj(tmp, user);
    else
      core::write_ply(tmp, user);
  });
}

ArtifactCodec mesh_artifact_codec() {
  ArtifactCodec c;
  c.type = kMeshArtifactType;
  c.version = 1;
  c.save = [](const Artifact& a, const std::string& dir) {
    const auto& typed = dynamic_cast<const ArtifactOf<MeshArtifact>&>(a);
    write_mesh_artifact_file((fs::path(dir) / "mesh.bin").string(), typed.value);
    return std::vector<std::string>{"mesh.bin"};
  };
  c.load = [](const std::string& dir) {
    return make_artifact(read_mesh_artifact_file((fs::path(dir) / "mesh.bin").string()));
  };
  c.write_output = [](const Artifact& a, const std::string& path) {
    write_mesh_in_user_units(path, dynamic_cast<const ArtifactOf<MeshArtifact>&>(a).value);
  };
  return c;
}

}  // namespace rsp::pipeline
