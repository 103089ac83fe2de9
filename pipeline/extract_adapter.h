// Pipeline adapter of the `extract` stage (extract/extract_quads.h, extract/quad_metrics.h): one
// option table for the extraction and the quality metrics, and the registration.
#pragma once
#include "extract/extract_quads.h"
#include "extract/quad_metrics.h"
#include "extract/smooth.h"
#include "pipeline/option_table.h"
#include "pipeline/registry.h"

namespace rsp::pipeline {

// MetricsOptions::target_faces is not an option: it is the derived goal of the config target.
// SmoothOptions::iterations > 0 relaxes the quad mesh on the input surface (off by default); the
// metrics are then those of the smoothed mesh, with the unsmoothed ones under "unsmoothed".
struct ExtractStageOptions : extract::ExtractOptions, extract::MetricsOptions, extract::SmoothOptions {
  bool write_partial = false;  // on failure: <output stem>_partial.obj and <output stem>_report.txt beside the output
};

const OptionTable<ExtractStageOptions>& extract_options_table();

// Registers the QuadMesh codec and the `extract` stage: features, quantize -> ExtractArtifact.
// The quad mesh is in the user's units; metrics compare it with the feature mesh (user units).
void register_extract_stage(StageRegistry& registry);

}  // namespace rsp::pipeline
