// The CutGraph artifact (output of `cut`, stages/cut/cut_graph.h). Stored as one little-endian binary
// file, cut_graph.bin (pipeline/binary_io.h); every array is an i64 count then its elements:
//   "RSPCUTG\0" | u32 format=1 | u32 0 | u8 edge_cut | i32 vertex_cut_degree | u8 vertex_is_node
//   | i32 corner_copy | i32 copy_vertex | i8 halfedge_jump | i64 #arcs, per arc: i32 vertices,
//   i32 halfedges, i32 jump | i32 edge_arc | i32 num_cut_edges | i32 num_pruned_edges
#pragma once
#include <memory>
#include <string>

#include "core/mesh.h"
#include "pipeline/artifact.h"
#include "stages/cut/cut_graph.h"

namespace rsp::pipeline {

struct CutArtifact {
  stages::CutGraph cut;
  // Not stored: when set, the codec also writes cut.obj (mesh + one l line per arc) on this mesh
  // (the feature mesh in user units) into the cache entry.
  std::shared_ptr<const core::Mesh> debug_mesh;
};

constexpr const char* kCutArtifactType = "CutGraph";
constexpr const char* kCutDebugObj = "cut.obj";

void write_cut_artifact_file(const std::string& path, const stages::CutGraph& cut);
// Throws Error(io) if the file is unreadable, truncated or inconsistent (the reason is in the message).
stages::CutGraph read_cut_artifact_file(const std::string& path);

ArtifactCodec cut_artifact_codec();

}  // namespace rsp::pipeline
