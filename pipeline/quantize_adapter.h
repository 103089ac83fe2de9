// Pipeline adapter of the `quantize` stage (quantize/quantize.h): its option table and registration.
// The quad size comes from the top-level config "target" (faces, or edge_length in the input's units
// converted through the load transform), which is part of the stage's cache key.
#pragma once
#include "pipeline/option_table.h"
#include "pipeline/registry.h"
#include "quantize/quantize.h"

namespace rsp::pipeline {

struct Config;

// QuantizeOptions without its two target fields (they come from Config::target).
const OptionTable<quantize::QuantizeOptions>& quantize_options_table();

// The options of the stage with the target filled in: faces -> target_faces; edge_length ->
// target_edge_length = edge_length * transform_scale (normalized units of the seamless map).
quantize::QuantizeOptions quantize_options_for(const Json& resolved, const Config& config, double transform_scale);

// Registers the IntegerGridMap codec and the `quantize` stage: features, frame_field, integrate ->
// QuantizeArtifact (+ quantize_report.json in the cache entry).
void register_quantize_stage(StageRegistry& registry);

}  // namespace rsp::pipeline
