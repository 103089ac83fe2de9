// core/hash (FIPS 180-4 / NIST CSRC example vectors), core/log and core/progress.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/hash.h"
#include "core/log.h"
#include "core/progress.h"
#include "pipeline_test_util.h"

namespace {
namespace core = rsp::core;
namespace pipeline = rsp::pipeline;
namespace tu = rsp::testing;

TEST(Sha256, NistVectors) {
  EXPECT_EQ(core::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(core::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(core::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(core::sha256_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu"),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  EXPECT_EQ(core::sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PaddingBoundaries) {
  // Lengths around the 55/56/64-byte padding edges must differ from each other and be stable
  // when fed in pieces.
  std::string prev;
  for (int n : {55, 56, 57, 63, 64, 65, 119, 120}) {
    std::string msg(n, 'x');
    std::string one = core::sha256_hex(msg);
    core::Sha256 h;
    for (char c : msg) h.update(&c, 1);
    EXPECT_EQ(h.hex_digest(), one) << n;
    EXPECT_NE(one, prev);
    prev = one;
  }
}

TEST(Sha256, IncrementalEqualsOneShot) {
  std::string data;
  for (int i = 0; i < 10000; ++i) data.push_back(char(i * 31 + 7));
  core::Sha256 h;
  std::size_t pos = 0, step = 1;
  while (pos < data.size()) {
    std::size_t n = std::min(step, data.size() - pos);
    h.update(data.data() + pos, n);
    pos += n;
    step = step * 3 % 97 + 1;
  }
  EXPECT_EQ(h.hex_digest(), core::sha256_hex(data));
}

TEST(Sha256, FileMatchesBytesAndMissingFileIsMissingInput) {
  tu::ScratchDir dir;
  std::string content = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  tu::spit(dir / "t.obj", content);
  EXPECT_EQ(core::sha256_file_hex(dir / "t.obj"), core::sha256_hex(content));
  try {
    core::sha256_file_hex(dir / "nope.obj");
    FAIL() << "expected an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.code(), core::ErrorCode::missing_input);
  }
}

struct LogCapture {
  std::ostringstream os;
  core::LogLevel saved = core::log_level();
  LogCapture() { core::set_log_stream(&os); }
  ~LogCapture() {
    core::set_log_stream(nullptr);
    core::set_log_level(saved);
  }
};

TEST(Log, LevelsFilterMessages) {
  LogCapture cap;
  core::set_log_level(core::LogLevel::quiet);
  core::log_info("info-q");
  core::log_debug("debug-q");
  core::log_warn("warn-q");
  core::set_log_level(core::LogLevel::info);
  core::log_info("info-i");
  core::log_debug("debug-i");
  core::set_log_level(core::LogLevel::debug);
  core::log_debug("debug-d");
  core::log_error("err-d");
  EXPECT_EQ(cap.os.str(), "warning: warn-q\ninfo-i\ndebug: debug-d\nerror: err-d\n");
}

TEST(Progress, PlainLinesAreThrottled) {
  LogCapture cap;
  core::set_log_level(core::LogLevel::info);
  std::ostringstream os;
  {
    core::ProgressStyle style;
    style.stream = &os;
    style.tty = 0;
    style.line_interval_s = 3600.0;  // nothing between start and finish
    core::Progress p("solve", 1000, style);
    for (int i = 0; i < 1000; ++i) p.advance();
    p.finish();
    EXPECT_EQ(p.lines_emitted(), 1);
  }
  EXPECT_EQ(os.str().find('\r'), std::string::npos);
  EXPECT_NE(os.str().find("solve: 100% (1000/1000)"), std::string::npos);
  EXPECT_NE(os.str().find(" done\n"), std::string::npos);

  std::ostringstream os2;
  core::ProgressStyle unthrottled;
  unthrottled.stream = &os2;
  unthrottled.tty = 0;
  unthrottled.line_interval_s = 0.0;
  core::Progress q("count", 4, unthrottled);
  for (int i = 0; i < 4; ++i) q.advance();
  q.finish();
  EXPECT_EQ(q.lines_emitted(), 5);  // 4 updates + the final line
  EXPECT_NE(os2.str().find("count:  50% (2/4)"), std::string::npos);
}

TEST(Progress, TtyBarRedrawsInPlaceAndQuietIsSilent) {
  LogCapture cap;
  core::set_log_level(core::LogLevel::info);
  std::ostringstream os;
  core::ProgressStyle style;
  style.stream = &os;
  style.tty = 1;
  style.bar_interval_s = 0.0;
  style.bar_width = 10;
  {
    core::Progress p("bar", 10, style);
    for (int i = 0; i < 10; ++i) p.advance();
  }  // destructor finishes
  std::string s = os.str();
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1);  // one line, redrawn with \r
  EXPECT_EQ(std::count(s.begin(), s.end(), '\r'), 11);
  EXPECT_NE(s.find("bar [##########] 100%"), std::string::npos);

  core::set_log_level(core::LogLevel::quiet);
  std::ostringstream quiet_os;
  style.stream = &quiet_os;
  core::Progress q("quiet", 10, style);
  q.set(5);
  q.finish();
  EXPECT_EQ(q.lines_emitted(), 0);
  EXPECT_TRUE(quiet_os.str().empty());
}

}  // namespace
