#include "pipeline/product.h"

#include "pipeline/load_adapter.h"

namespace rsp::pipeline {

StageRegistry product_registry() {
  StageRegistry registry;
  register_load_stage(registry);
  return registry;
}

}  // namespace rsp::pipeline
