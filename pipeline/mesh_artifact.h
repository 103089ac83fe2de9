// The Mesh artifact (output of `load`): the normalized triangle mesh and the transform back to the
// user's units. Stored as one deterministic little-endian binary file, mesh.bin:
//   "RSPMESH\0" | u32 format=1 | u32 0 | i64 #V | i64 #F | f64 translation[3] | f64 scale
//   | #V*3 f64 positions (row-major) | #F*3 i32 vertex ids
#pragma once
#include <string>

#include "core/mesh.h"
#include "pipeline/artifact.h"

namespace rsp::pipeline {

struct MeshArtifact {
  core::Mesh mesh;                     // normalized coordinates (total area 1 unless disabled)
  core::NormalizeTransform transform;  // user units -> mesh coordinates
  // A connected component's share of the whole input's area (pipeline/components.h); 1 for a whole mesh.
  // Not stored in mesh.bin: component artifacts are seeds rebuilt from the whole mesh on every run.
  double area_share = 1.0;
};

constexpr const char* kMeshArtifactType = "Mesh";

void write_mesh_artifact_file(const std::string& path, const MeshArtifact& artifact);
// Throws Error(io) if the file is unreadable or malformed (the reason is in the message).
MeshArtifact read_mesh_artifact_file(const std::string& path);

// Writes the mesh in the user's units (inverse transform), OBJ or PLY chosen by extension.
void write_mesh_in_user_units(const std::string& path, const MeshArtifact& artifact);

ArtifactCodec mesh_artifact_codec();

}  // namespace rsp::pipeline
