// The FeatureMesh artifact (output of `features`): the refined mesh with its constrained edges,
// curves and corners, plus the transform back to the user's units (carried over from `load`).
// Stored as one deterministic little-endian binary file, feature_mesh.bin (pipeline/binary_io.h):
//   "RSPFEAT\0" | u32 format=1 | u32 0 | f64 translation[3] | f64 scale
//   | i64 #V, #V*3 f64 positions (row-major) | i64 #F, #F*3 i32 vertex ids
//   | i64 #E, #E u8 edge_constrained | i64 #E, #E u8 edge_boundary | i64 #E, #E i32 edge_curve
//   | i64 #C, #C i32 feature_corners | i32 num_curves | i32 num_input_vertices
#pragma once
#include <string>

#include "core/mesh.h"
#include "pipeline/artifact.h"
#include "stages/features/feature_mesh.h"

namespace rsp::pipeline {

struct FeatureMeshArtifact {
  stages::FeatureMesh features;        // normalized coordinates (as the `load` mesh)
  core::NormalizeTransform transform;  // user units -> mesh coordinates
  // Not stored: when set, the codec also writes features.obj (curves as l lines, corners as p
  // records, in user units) into the cache entry.
  bool write_debug_obj = false;
};

constexpr const char* kFeatureMeshArtifactType = "FeatureMesh";
constexpr const char* kFeaturesDebugObj = "features.obj";

void write_feature_mesh_artifact_file(const std::string& path, const FeatureMeshArtifact& artifact);
// Throws Error(io) if the file is unreadable, truncated or inconsistent (the reason is in the message).
FeatureMeshArtifact read_feature_mesh_artifact_file(const std::string& path);

// The feature mesh with positions in user units (for the debug OBJ).
stages::FeatureMesh feature_mesh_in_user_units(const FeatureMeshArtifact& artifact);

// write_output: the refined mesh in user units (OBJ or PLY by extension).
ArtifactCodec feature_mesh_artifact_codec();

}  // namespace rsp::pipeline
