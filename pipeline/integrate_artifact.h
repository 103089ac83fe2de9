// The Parameterization artifact (output of `integrate`, stages/integrate/integrate.h), plus its
// quality report (stages/integrate/param_report.h) as param_report.json in the cache entry.
// parameterization.bin is little-endian binary (pipeline/binary_io.h); arrays are an i64 count then
// elements, 2D point arrays a flat f64 array (count 2n):
//   "RSPPARM\0" | u32 format=1 | u32 0 | pts corner_uv | pts copy_uv | i32 corner_copy
//   | i8 halfedge_rotation | i32 arc_rotation | pts arc_translation | pts halfedge_translation
//   | i8 halfedge_axis | pts target_edge_vector | f64 uv_extent, seam_residual,
//   translation_residual, alignment_residual, edge_vector_error | i32 num_seam_rows,
//   num_alignment_rows, num_redundant_rows, num_free_variables, num_deferred_rows,
//   num_refinement_steps | i64 reduced_nonzeros, reduction_nonzeros | i32 max_expression_terms,
//   num_clamped_weights
#pragma once
#include <memory>
#include <string>

#include "pipeline/artifact.h"
#include "pipeline/json_util.h"
#include "stages/features/feature_mesh.h"
#include "stages/integrate/integrate.h"
#include "stages/integrate/param_report.h"

namespace rsp::pipeline {

struct IntegrateArtifact {
  stages::Parameterization param;
  Json report = Json::object();  // param_report_json(...), stored as param_report.json
  // Not stored: when set, the codec also writes parameterization.obj (v, vt per corner, f v/vt,
  // constrained edges as l lines) on this feature mesh (user units) into the cache entry.
  std::shared_ptr<const stages::FeatureMesh> debug_mesh;
};

constexpr const char* kIntegrateArtifactType = "Parameterization";
constexpr const char* kIntegrateDebugObj = "parameterization.obj";
constexpr const char* kParamReportFile = "param_report.json";

void write_parameterization_artifact_file(const std::string& path, const stages::Parameterization& param);
// Throws Error(io) if the file is unreadable, truncated or inconsistent (the reason is in the message).
stages::Parameterization read_parameterization_artifact_file(const std::string& path);

Json param_report_json(const stages::ParamReport& report);

ArtifactCodec integrate_artifact_codec();

}  // namespace rsp::pipeline
