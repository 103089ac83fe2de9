#include "core/log.h"

#include <atomic>
#include <iostream>
#include <mutex>

namespace rsp::core {
namespace {

std::atomic<int> g_level{static_cast<int>(LogLevel::info)};
std::ostream* g_stream = nullptr;
std::mutex g_mutex;

void emit(const char* prefix, const std::string& message) {
  std::lock_guard<std::mutex> lock(g_mutex);
  std::ostream& os = g_stream ? *g_stream : std::cerr;
  os << prefix << message << '\n';
  os.flush();
}

}  // namespace

void set_log_level(LogLevel level) { g_level = static_cast<int>(level); }
LogLevel log_level() { return static_cast<LogLevel>(g_level.load()); }
bool log_enabled(LogLevel level) { return static_cast<int>(level) <= g_level.load(); }

void set_log_stream(std::ostream* stream) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_stream = stream;
}
std::ostream& log_stream() { return g_stream ? *g_stream : std::cerr; }

void log_info(const std::string& message) {
  if (log_enabled(LogLevel::info)) emit("", message);
}
void log_debug(const std::string& message) {
  if (log_enabled(LogLevel::debug)) emit("debug: ", message);
}
void log_warn(const std::string& message) { emit("warning: ", message); }
void log_error(const std::string& message) { emit("error: ", message); }

}  // namespace rsp::core
