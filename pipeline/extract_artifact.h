// The QuadMesh artifact (output of `extract`, extract/quad_mesh.h): the pure quad mesh in the user's
// units, its quality metrics (extract/quad_metrics.h) as metrics.json and the extraction report as
// extract_report.txt in the cache entry. quad_mesh.bin is little-endian binary (pipeline/binary_io.h):
//   "RSPQUAD\0" | u32 format=1 | u32 0 | i64 #V, #V*3 f64 positions | i64 #Q, #Q*4 i32 vertex ids
//   | i64 #L, #L*2 i32 feature edge vertex ids | i64 #V i32 vertex_source
// write_output writes the mesh (OBJ or PLY by extension) and <output stem>.metrics.json beside it.
#pragma once
#include <string>

#include "extract/quad_mesh.h"
#include "extract/quad_metrics.h"
#include "extract/smooth.h"
#include "pipeline/artifact.h"
#include "pipeline/json_util.h"

namespace rsp::pipeline {

struct ExtractArtifact {
  extract::QuadMesh mesh;         // user units
  Json metrics = Json::object();  // quad_metrics_json(...), stored as metrics.json
  std::string report_text;        // ExtractReport::summary(), stored as extract_report.txt
};

constexpr const char* kExtractArtifactType = "QuadMesh";
constexpr const char* kMetricsFile = "metrics.json";
constexpr const char* kExtractReportFile = "extract_report.txt";

void write_quad_mesh_artifact_file(const std::string& path, const extract::QuadMesh& mesh);
// Throws Error(io) if the file is unreadable, truncated or inconsistent (the reason is in the message).
extract::QuadMesh read_quad_mesh_artifact_file(const std::string& path);

Json quad_metrics_json(const extract::QuadMetrics& metrics);
// The smoothing facts stored under metrics.json "smoothing".
Json smooth_report_json(const extract::SmoothReport& report, const extract::SmoothOptions& options);

// out/x.obj -> out/x.metrics.json
std::string metrics_path_for(const std::string& output);

// Writes the quad mesh to `path` (.obj or .ply; through a temporary file renamed into place).
void write_quad_mesh_output(const std::string& path, const extract::QuadMesh& mesh);

ArtifactCodec extract_artifact_codec();

}  // namespace rsp::pipeline
