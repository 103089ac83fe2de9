#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "core/log.h"

namespace rsp::core {

Progress::Progress(std::string label, std::int64_t total, ProgressStyle style)
    : label_(std::move(label)), total_(std::max<std::int64_t>(total, 0)), style_(style) {
  tty_ = style_.tty < 0 ? (isatty(STDERR_FILENO) == 1) : (style_.tty == 1);
  enabled_ = log_enabled(LogLevel::info);
  start_ = last_draw_ = std::chrono::steady_clock::now();
}

Progress::~Progress() {
  try {
    finish();
  } catch (...) {
  }
}

void Progress::set(std::int64_t done) {
  done_ = std::clamp<std::int64_t>(done, 0, total_);
  if (!enabled_ || finished_) return;
  auto now = std::chrono::steady_clock::now();
  double since = std::chrono::duration<double>(now - last_draw_).count();
  double interval = tty_ ? style_.bar_interval_s : style_.line_interval_s;
  // Plain lines: nothing before the first interval has elapsed, so quick loops print one line only.
  if (since < interval) return;
  draw(false);
}

void Progress::advance(std::int64_t steps) { set(done_ + steps); }

void Progress::finish() {
  if (finished_) return;
  done_ = total_;
  if (enabled_) draw(true);
  finished_ = true;
}

void Progress::draw(bool final) {
  std::ostream& os = style_.stream ? *style_.stream : log_stream();
  last_draw_ = std::chrono::steady_clock::now();
  double elapsed = std::chrono::duration<double>(last_draw_ - start_).count();
  double fraction = total_ > 0 ? double(done_) / double(total_) : 1.0;
  char tail[96];
  std::snprintf(tail, sizeof tail, " %3d%% (%lld/%lld) %.1fs", int(fraction * 100.0 + 1e-9),
                static_cast<long long>(done_), static_cast<long long>(total_), elapsed);
  if (tty_) {
    int filled = int(fraction * style_.bar_width);
    os << '\r' << label_ << " [" << std::string(filled, '#')
       << std::string(style_.bar_width - filled, '.') << ']' << tail;
    if (final) os << '\n';
  } else {
    os << label_ << ':' << tail << (final ? " done" : "") << '\n';
  }
  os.flush();
  ++lines_emitted_;
}

}  // namespace rsp::core
