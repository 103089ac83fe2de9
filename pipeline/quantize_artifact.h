// The IntegerGridMap artifact (output of `quantize`, quantize/integer_grid_map.h) with the transform
// back to the user's units, plus the QuantizeReport as quantize_report.json in the cache entry.
// integer_grid_map.bin is little-endian binary (pipeline/binary_io.h):
//   "RSPIGMP\0" | u32 format=1 | u32 0 | f64 translation[3] | f64 scale
//   | i64 #V, #V*3 f64 positions | i64 #F, #F*3 i32 vertex ids | pts corner_uv (i64 2#H, f64 ...)
//   | i64 #E, per edge: i8 rotation, i64 tu, i64 tv | i64 #E u8 edge_feature | i64 #V i32 vertex_index_quarters
#pragma once
#include <string>

#include "core/mesh.h"
#include "pipeline/artifact.h"
#include "pipeline/json_util.h"
#include "quantize/quantize.h"

namespace rsp::pipeline {

struct QuantizeArtifact {
  quantize::IntegerGridMap igm;        // on the normalized feature mesh
  core::NormalizeTransform transform;  // user units -> igm.mesh coordinates
  Json report = Json::object();        // quantize_report_json(...), stored as quantize_report.json
};

constexpr const char* kQuantizeArtifactType = "IntegerGridMap";
constexpr const char* kQuantizeReportFile = "quantize_report.json";

void write_igm_artifact_file(const std::string& path, const QuantizeArtifact& artifact);
// Throws Error(io) if the file is unreadable, truncated or inconsistent (the reason is in the message).
QuantizeArtifact read_igm_artifact_file(const std::string& path);

Json quantize_report_json(const quantize::QuantizeReport& report, const quantize::IgmValidity& validity);

ArtifactCodec quantize_artifact_codec();

}  // namespace rsp::pipeline
