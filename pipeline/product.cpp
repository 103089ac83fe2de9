#include "pipeline/product.h"

#include "pipeline/features_adapter.h"
#include "pipeline/frame_field_adapter.h"
#include "pipeline/load_adapter.h"

namespace rsp::pipeline {

StageRegistry product_registry() {
  StageRegistry registry;
  register_load_stage(registry);
  register_features_stage(registry);
  register_frame_field_stage(registry);
  return registry;
}

}  // namespace rsp::pipeline
