// Logging to stderr with three levels: quiet (warnings and errors only), info (default), debug.
#pragma once
#include <ostream>
#include <string>

namespace rsp::core {

enum class LogLevel : int { quiet = 0, info = 1, debug = 2 };

void set_log_level(LogLevel level);
LogLevel log_level();
bool log_enabled(LogLevel level);  // true if messages of `level` are printed

// Redirects log output (default: std::cerr). Pass nullptr to restore stderr. For tests.
void set_log_stream(std::ostream* stream);
std::ostream& log_stream();

void log_info(const std::string& message);   // printed at info and debug
void log_debug(const std::string& message);  // printed at debug only
void log_warn(const std::string& message);   // always printed, prefixed "warning: "
void log_error(const std::string& message);  // always printed, prefixed "error: "

}  // namespace rsp::core
