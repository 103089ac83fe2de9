// Pipeline adapter of the `integrate` stage (stages/integrate): its option table and its registration.
#pragma once
#include "pipeline/option_table.h"
#include "pipeline/registry.h"
#include "stages/integrate/integrate.h"

namespace rsp::pipeline {

// IntegrateOptions with its two FillLimit structs flattened into four keys, plus the debug OBJ.
struct IntegrateStageOptions {
  bool align_constrained = stages::IntegrateOptions{}.align_constrained;
  double min_edge_weight = stages::IntegrateOptions{}.min_edge_weight;
  bool reject_forced_degenerate = stages::IntegrateOptions{}.reject_forced_degenerate;
  int fill_max_terms = stages::IntegrateOptions{}.fill_limit.max_terms;
  long fill_max_fill = stages::IntegrateOptions{}.fill_limit.max_fill;
  int retry_fill_max_terms = stages::IntegrateOptions{}.retry_fill_limit.max_terms;
  long retry_fill_max_fill = stages::IntegrateOptions{}.retry_fill_limit.max_fill;
  int schur_max_rows = stages::IntegrateOptions{}.schur_max_rows;
  int flip_reweight_rounds = stages::IntegrateOptions{}.flip_reweight_rounds;
  double flip_reweight_factor = stages::IntegrateOptions{}.flip_reweight_factor;
  double flip_reweight_min_weight = stages::IntegrateOptions{}.flip_reweight_min_weight;
  int flip_reweight_rings = stages::IntegrateOptions{}.flip_reweight_rings;
  bool write_debug_obj = false;  // also store parameterization.obj (vt per corner) in the cache entry

  stages::IntegrateOptions to_integrate_options() const;
};

const OptionTable<IntegrateStageOptions>& integrate_options_table();

// Registers the Parameterization codec and the `integrate` stage: features, frame_field, rsp, cut ->
// IntegrateArtifact (+ param_report.json in the cache entry).
void register_integrate_stage(StageRegistry& registry);

}  // namespace rsp::pipeline
