// Pipeline adapter of the `cut` stage (stages/cut/cut_graph.h): its option table and its registration.
#pragma once
#include "pipeline/option_table.h"
#include "pipeline/registry.h"
#include "stages/cut/cut_graph.h"

namespace rsp::pipeline {

struct CutStageOptions : stages::CutOptions {
  bool write_debug_obj = false;  // also store cut.obj (mesh + cut arcs as l lines) in the cache entry
};

const OptionTable<CutStageOptions>& cut_options_table();

// Registers the CutGraph codec and the `cut` stage: FeatureMeshArtifact + FrameFieldArtifact -> CutArtifact.
// The stage fails (stage_failed) unless check_cut_graph accepts the cut (a disk through every cone).
void register_cut_stage(StageRegistry& registry);

}  // namespace rsp::pipeline
