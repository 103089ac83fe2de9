// Progress reporting for loops that can take more than a second.
// On a terminal (isatty(stderr)) a single redrawn bar; otherwise plain lines, throttled so that logs
// stay short. Silent at LogLevel::quiet.
#pragma once
#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>

namespace rsp::core {

struct ProgressStyle {
  std::ostream* stream = nullptr;  // nullptr: the log stream (stderr)
  int tty = -1;                    // 1 bar, 0 plain lines, -1 detect with isatty(stderr)
  double bar_interval_s = 0.1;     // minimum time between two redraws of the bar
  double line_interval_s = 2.0;    // minimum time between two plain lines
  int bar_width = 30;
};

class Progress {
 public:
  Progress(std::string label, std::int64_t total, ProgressStyle style = {});
  ~Progress();  // calls finish() if not done yet
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void set(std::int64_t done);          // absolute position (clamped to [0, total])
  void advance(std::int64_t steps = 1);
  void finish();                         // final line / completes the bar
  int lines_emitted() const { return lines_emitted_; }  // plain lines or bar redraws written

 private:
  void draw(bool final);
  std::string label_;
  std::int64_t total_;
  std::int64_t done_ = 0;
  ProgressStyle style_;
  bool tty_ = false;
  bool enabled_ = true;
  bool finished_ = false;
  int lines_emitted_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  bool drawn_once_ = false;
};

}  // namespace rsp::core
