// The product pipeline: the stages that exist, in order. Each stage issue adds one line here.
#pragma once
#include "pipeline/registry.h"

namespace rsp::pipeline {

StageRegistry product_registry();

}  // namespace rsp::pipeline
