// Pipeline adapter of the `rsp` stage (stages/rsp): its option table and its registration.
#pragma once
#include "pipeline/option_table.h"
#include "pipeline/registry.h"
#include "stages/rsp/rsp_options.h"

namespace rsp::pipeline {

const OptionTable<stages::RspOptions>& rsp_options_table();

// Registers the RspSolution codec and the `rsp` stage: FeatureMeshArtifact + FrameFieldArtifact ->
// RspArtifact. The curvature objective's aspect target is FrameField::vertex_curvature_aspect
// (filled when stages.frame_field.mode is "curvature").
void register_rsp_stage(StageRegistry& registry);

}  // namespace rsp::pipeline
