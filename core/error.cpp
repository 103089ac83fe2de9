#include "core/error.h"

namespace rsp::core {

const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::stage_failed: return "stage_failed";
    case ErrorCode::usage: return "usage";
    case ErrorCode::bad_input_data: return "bad_input_data";
    case ErrorCode::missing_input: return "missing_input";
    case ErrorCode::internal: return "internal";
    case ErrorCode::io: return "io";
    case ErrorCode::bad_config: return "bad_config";
  }
  return "unknown";
}

void throw_internal(const char* file, int line, const std::string& message) {
  throw Error(ErrorCode::internal, std::string(file) + ":" + std::to_string(line) + ": " + message);
}

}  // namespace rsp::core
