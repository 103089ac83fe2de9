// The FrameField artifact (output of `frame_field`, stages/frame_field/frame_field.h). Stored as one
// deterministic little-endian binary file, frame_field.bin (pipeline/binary_io.h); every array is
// an i64 count followed by its elements:
//   "RSPFFLD\0" | u32 format=1 | u32 0 | f64 face_angle | i32 edge_jump | f64 edge_omega0
//   | u8 edge_in_tree | i8 corner_sign | f64 vertex_index | u8 vertex_odd_cone | i32 cones
//   | u8 face_fixed | i32 boundary_cones | f64 vertex_curvature_aspect (#V or empty) | i32 seed_face
#pragma once
#include <memory>
#include <string>

#include "core/mesh.h"
#include "pipeline/artifact.h"
#include "stages/frame_field/frame_field.h"

namespace rsp::pipeline {

struct FrameFieldArtifact {
  stages::FrameField field;
  // Not stored: when set, the codec also writes frame_field.obj (crosses as l segments, cones as
  // p records) on this mesh (the feature mesh in user units) into the cache entry.
  std::shared_ptr<const core::Mesh> debug_mesh;
};

constexpr const char* kFrameFieldArtifactType = "FrameField";
constexpr const char* kFrameFieldDebugObj = "frame_field.obj";

void write_frame_field_artifact_file(const std::string& path, const stages::FrameField& field);
// Throws Error(io) if the file is unreadable, truncated or inconsistent (the reason is in the message).
stages::FrameField read_frame_field_artifact_file(const std::string& path);

ArtifactCodec frame_field_artifact_codec();

}  // namespace rsp::pipeline
