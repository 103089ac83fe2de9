#include "pipeline/product.h"

#include "pipeline/cut_adapter.h"
#include "pipeline/extract_adapter.h"
#include "pipeline/features_adapter.h"
#include "pipeline/frame_field_adapter.h"
#include "pipeline/integrate_adapter.h"
#include "pipeline/load_adapter.h"
#include "pipeline/quantize_adapter.h"
#include "pipeline/rsp_adapter.h"

namespace rsp::pipeline {

StageRegistry product_registry() {
  StageRegistry registry;
  register_load_stage(registry);
  register_features_stage(registry);
  register_frame_field_stage(registry);
  register_rsp_stage(registry);
  register_cut_stage(registry);
  register_integrate_stage(registry);
  register_quantize_stage(registry);
  register_extract_stage(registry);
  return registry;
}

}  // namespace rsp::pipeline
