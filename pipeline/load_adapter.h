// Pipeline adapter of the `load` stage (stages/load): its option table and its registration.
#pragma once
#include "pipeline/option_table.h"
#include "pipeline/registry.h"
#include "stages/load/load_stage.h"

namespace rsp::pipeline {

const OptionTable<stages::LoadOptions>& load_options_table();

// Registers the Mesh codec (if absent) and the `load` stage: file -> MeshArtifact.
void register_load_stage(StageRegistry& registry);

}  // namespace rsp::pipeline
