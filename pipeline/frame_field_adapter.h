// Pipeline adapter of the `frame_field` stage (stages/frame_field): its option table and its registration.
#pragma once
#include "pipeline/option_table.h"
#include "pipeline/registry.h"
#include "stages/frame_field/frame_field_stage.h"

namespace rsp::pipeline {

// The algorithm's options plus what only the pipeline needs.
struct FrameFieldStageOptions : stages::FrameFieldOptions {
  bool write_debug_obj = false;  // also store frame_field.obj (crosses and cones) in the cache entry
};

const OptionTable<FrameFieldStageOptions>& frame_field_options_table();

// Registers the FrameField codec and the `frame_field` stage: FeatureMeshArtifact -> FrameFieldArtifact.
void register_frame_field_stage(StageRegistry& registry);

}  // namespace rsp::pipeline
