// One error type for the whole product; the CLI maps codes to exit statuses (sysexits.h style).
#pragma once
#include <sstream>
#include <stdexcept>
#include <string>

namespace rsp::core {

enum class ErrorCode : int {
  stage_failed = 1,    // a stage ran and failed (solver did not converge, ...)
  usage = 64,          // bad command line
  bad_input_data = 65, // input mesh is invalid (non-manifold, NaN, ...)
  missing_input = 66,  // input file missing or unreadable
  internal = 70,       // a bug: an invariant did not hold
  io = 74,             // cannot write output / cache
  bad_config = 78,     // malformed or invalid configuration
};

// Exit status for an error code (the numeric value of the enum).
inline int exit_status(ErrorCode code) { return static_cast<int>(code); }
const char* error_code_name(ErrorCode code);

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

[[noreturn]] void throw_internal(const char* file, int line, const std::string& message);

}  // namespace rsp::core

// Internal invariant check with file and line; throws Error(internal).
#define RSP_ASSERT(cond, msg)                                                    \
  do {                                                                           \
    if (!(cond)) {                                                               \
      std::ostringstream rsp_assert_os_;                                         \
      rsp_assert_os_ << "assertion failed: " #cond ": " << msg;                  \
      ::rsp::core::throw_internal(__FILE__, __LINE__, rsp_assert_os_.str());     \
    }                                                                            \
  } while (0)
