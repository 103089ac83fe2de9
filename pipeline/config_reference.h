// Generated configuration reference (docs/config.md) from the option tables.
#pragma once
#include <string>

#include "pipeline/registry.h"

namespace rsp::pipeline {

std::string config_reference_markdown(const StageRegistry& registry);

}  // namespace rsp::pipeline
