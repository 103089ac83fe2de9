#include "pipeline/cut_artifact.h"

#include <filesystem>
#include <vector>

#include "pipeline/binary_io_extra.h"

namespace rsp::pipeline {
namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'R', 'S', 'P', 'C', 'U', 'T', 'G', '\0'};
constexpr std::uint32_t kFormat = 1;
constexpr const char* kFile = "cut_graph.bin";

}  // namespace

void write_cut_artifact_file(const std::string& path, const stages::CutGraph& c) {
  ByteWriter w;
  w.put_header(kMagic, kFormat);
  w.put_vector<std::uint8_t>(c.edge_cut);
  w.put_vector<std::int32_t>(c.vertex_cut_degree);
  w.put_vector<std::uint8_t>(c.vertex_is_node);
  w.put_vector<std::int32_t>(c.corner_copy);
  w.put_vector<std::int32_t>(c.copy_vertex);
  w.put_vector<std::int8_t>(c.halfedge_jump);
  w.put(std::int64_t(c.arcs.size()));
  for (const auto& a : c.arcs) {
    w.put_vector<std::int32_t>(a.vertices);
    w.put_vector<std::int32_t>(a.halfedges);
    w.put(std::int32_t(a.jump));
  }
  w.put_vector<std::int32_t>(c.edge_arc);
  w.put(std::int32_t(c.num_cut_edges));
  w.put(std::int32_t(c.num_pruned_edges));
  w.write_file(path);
}

stages::CutGraph read_cut_artifact_file(const std::string& path) {
  ByteReader r(path, "cut graph artifact");
  r.expect_header(kMagic, kFormat);
  stages::CutGraph c;
  c.edge_cut = get_flags(r, "edge_cut");
  c.vertex_cut_degree = r.get_vector<std::int32_t, int>("vertex_cut_degree");
  c.vertex_is_node = get_flags(r, "vertex_is_node");
  c.corner_copy = r.get_vector<std::int32_t, int>("corner_copy");
  c.copy_vertex = r.get_vector<std::int32_t, int>("copy_vertex");
  c.halfedge_jump = r.get_vector<std::int8_t, int>("halfedge_jump");
  const auto na = r.get<std::int64_t>("arc count");
  if (na < 0 || na > (1LL << 31)) r.fail("bad arc count");
  c.arcs.resize(static_cast<std::size_t>(na));
  for (auto& a : c.arcs) {
    a.vertices = r.get_vector<std::int32_t, int>("arc vertices");
    a.halfedges = r.get_vector<std::int32_t, int>("arc halfedges");
    a.jump = r.get<std::int32_t>("arc jump");
  }
  c.edge_arc = r.get_vector<std::int32_t, int>("edge_arc");
  c.num_cut_edges = r.get<std::int32_t>("num_cut_edges");
  c.num_pruned_edges = r.get<std::int32_t>("num_pruned_edges");
  r.expect_end();

  const std::size_t ne = c.edge_cut.size(), nv = c.vertex_cut_degree.size(), nh = c.corner_copy.size();
  expect_size(r, c.vertex_is_node, nv, "vertex_is_node");
  expect_size(r, c.halfedge_jump, nh, "halfedge_jump");
  expect_size(r, c.edge_arc, ne, "edge_arc");
  if (nh % 3 != 0) r.fail("corner_copy length is not a multiple of 3");
  expect_each_in(r, c.corner_copy, 0, (long long)c.copy_vertex.size() - 1, "corner_copy");
  expect_each_in(r, c.copy_vertex, 0, (long long)nv - 1, "copy_vertex");
  expect_each_in(r, c.halfedge_jump, 0, 3, "halfedge_jump");
  expect_each_in(r, c.edge_arc, -1, (long long)c.arcs.size() - 1, "edge_arc");
  expect_each_in(r, c.vertex_cut_degree, 0, 1LL << 31, "vertex_cut_degree");
  long long cut_edges = 0;
  for (char x : c.edge_cut) cut_edges += x;
  if (cut_edges != c.num_cut_edges) r.fail("num_cut_edges does not match edge_cut");
  for (const auto& a : c.arcs) {
    if (a.vertices.size() != a.halfedges.size() + 1) r.fail("arc vertices and halfedges do not match");
    expect_each_in(r, a.vertices, 0, (long long)nv - 1, "arc vertices");
    expect_each_in(r, a.halfedges, 0, (long long)nh - 1, "arc halfedges");
    if (a.jump < 0 || a.jump > 3) r.fail("arc jump outside 0..3");
  }
  if (c.num_pruned_edges < 0) r.fail("negative num_pruned_edges");
  return c;
}

ArtifactCodec cut_artifact_codec() {
  ArtifactCodec c;
  c.type = kCutArtifactType;
  c.version = 1;
  c.save = [](const Artifact& a, const std::string& dir) {
    const auto& typed = dynamic_cast<const ArtifactOf<CutArtifact>&>(a).value;
    write_cut_artifact_file((fs::path(dir) / kFile).string(), typed.cut);
    std::vector<std::string> files{kFile};
    if (typed.debug_mesh) {
      stages::write_cut_obj((fs::path(dir) / kCutDebugObj).string(), *typed.debug_mesh, typed.cut);
      files.push_back(kCutDebugObj);
    }
    return files;
  };
  c.load = [](const std::string& dir) {
    return make_artifact(CutArtifact{read_cut_artifact_file((fs::path(dir) / kFile).string()), {}});
  };
  return c;
}

}  // namespace rsp::pipeline
