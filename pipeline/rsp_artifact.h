// The RspSolution artifact (output of `rsp`, stages/rsp/rsp_options.h). Stored as one little-endian
// binary file, rsp_solution.bin (pipeline/binary_io.h); every array is an i64 count then elements:
//   "RSPRSPS\0" | u32 format=1 | u32 0 | f64 u (#V) | f64 v (#V) | f64 theta (#F)
//   | i64 #log, per iteration: i32 iteration, f64 max_residual, grad_lagrangian, kkt_residual, step,
//     objective, seconds, u8 merit, f64 extra_proximal
//   | u8 converged | i32 iterations | f64 max_residual, grad_lagrangian, objective
//   | i32 num_unknowns, num_residual_rows, num_linear_rows, num_fixed_faces, num_pinned_odd_cones
//   | u8 gauge_u
//   | u8 linear_solver (string bytes) | i32 lu_fallbacks | i32 merit_steps | f64 seconds
// The iteration times make the file differ between runs (the numbers u, v, theta do not).
#pragma once
#include <string>

#include "pipeline/artifact.h"
#include "pipeline/json_util.h"
#include "stages/rsp/rsp_options.h"

namespace rsp::pipeline {

struct RspArtifact {
  stages::RspSolution solution;
};

constexpr const char* kRspArtifactType = "RspSolution";

void write_rsp_artifact_file(const std::string& path, const stages::RspSolution& solution);
// Throws Error(io) if the file is unreadable, truncated or inconsistent (the reason is in the message).
stages::RspSolution read_rsp_artifact_file(const std::string& path);

// The Newton log as JSON rows {iteration, max_residual, grad_lagrangian, kkt_residual, step, objective,
// seconds, merit, extra_proximal}.
Json rsp_log_json(const std::vector<stages::RspIteration>& log);

ArtifactCodec rsp_artifact_codec();

}  // namespace rsp::pipeline
