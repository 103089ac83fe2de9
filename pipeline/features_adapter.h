// Pipeline adapter of the `features` stage (stages/features): its option table and its registration.
#pragma once
#include "pipeline/option_table.h"
#include "pipeline/registry.h"
#include "stages/features/features.h"

namespace rsp::pipeline {

// The algorithm's options plus what only the pipeline needs.
struct FeaturesStageOptions : stages::FeaturesOptions {
  bool write_debug_obj = false;  // also store features.obj (curves as l lines) in the cache entry
};

const OptionTable<FeaturesStageOptions>& features_options_table();

// Registers the FeatureMesh codec and the `features` stage: load's Mesh -> FeatureMeshArtifact.
void register_features_stage(StageRegistry& registry);

}  // namespace rsp::pipeline
