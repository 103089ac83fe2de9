// rsp-bench's subprocess runner: exit codes, signals, the time-limit kill of a whole process group,
// peak memory, and the peer command templates.
#include <gtest/gtest.h>
#include <unistd.h>

#include "benchmarks/batch/peers.h"
#include "benchmarks/batch/subprocess.h"
#include "core/error.h"
#include "tests/cli/cli_fixture.h"

namespace rsp::pipeline::bench {
namespace {

TEST(BenchSubprocess, ReportsExitCodeAndSignal) {
  const ProcessResult ok = run_process({"sh", "-c", "exit 3"}, 10.0);
  EXPECT_TRUE(ok.started);
  EXPECT_FALSE(ok.timed_out);
  EXPECT_FALSE(ok.signaled);
  EXPECT_EQ(ok.exit_code, 3);
  EXPECT_EQ(describe(ok, 10.0), "exit 3");

  const ProcessResult crash = run_process({"sh", "-c", "kill -SEGV $$"}, 10.0);
  EXPECT_TRUE(crash.signaled);
  EXPECT_EQ(crash.signal, 11);
  EXPECT_EQ(crash.exit_code, -1);
  EXPECT_NE(describe(crash, 10.0).find("killed by signal 11"), std::string::npos);

  const ProcessResult missing = run_process({"/nonexistent/tool-xyz"}, 10.0);
  EXPECT_FALSE(missing.started);
  EXPECT_NE(missing.error.find("could not start /nonexistent/tool-xyz"), std::string::npos);
}

class BenchSubprocessKill : public testing::CliScratchTest {};

TEST_F(BenchSubprocessKill, TimeLimitKillsTheWholeGroup) {
  // The shell's background child would outlive a kill of the shell alone.
  const std::string pidfile = at("child.pid");
  const ProcessResult r = run_process({"sh", "-c", "sleep 30 & echo $! > " + testing::quote(pidfile) + "; wait"}, 0.5);
  EXPECT_TRUE(r.started);
  EXPECT_TRUE(r.timed_out);
  EXPECT_TRUE(r.signaled);
  EXPECT_EQ(r.signal, 9);
  EXPECT_GE(r.wall_seconds, 0.5);
  EXPECT_LT(r.wall_seconds, 5.0);
  EXPECT_NE(describe(r, 0.5).find("time limit 0.5 s exceeded"), std::string::npos);
  const std::string pid = testing::slurp(pidfile);
  ASSERT_FALSE(pid.empty());
  const int child = std::stoi(pid);
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {  // reaped by init within a moment
    const std::string stat = testing::slurp("/proc/" + std::to_string(child) + "/stat");
    gone = stat.empty() || stat.find(") Z") != std::string::npos;
    if (!gone) usleep(20000);
  }
  EXPECT_TRUE(gone) << "background child " << child << " survived the time-limit kill";
}

class BenchSubprocessFiles : public testing::CliScratchTest {};

TEST_F(BenchSubprocessFiles, LogCapturesOutputAndPeakMemoryIsMeasured) {
  // python allocates ~200 MB; ru_maxrss of the child must see it.
  const ProcessResult r = run_process({"sh", "-c", "echo hello; echo oops >&2; /usr/bin/python3 -c 'b = bytearray(200 * 1024 * 1024); print(len(b))'"},
                                      30.0, at("log.txt"));
  ASSERT_EQ(r.exit_code, 0);
  const std::string log = testing::slurp(at("log.txt"));
  EXPECT_NE(log.find("hello"), std::string::npos);
  EXPECT_NE(log.find("oops"), std::string::npos);
  EXPECT_NE(log.find("209715200"), std::string::npos);
  EXPECT_GT(r.peak_rss_mb, 190.0);
  EXPECT_LT(r.peak_rss_mb, 1000.0);
}

TEST(BenchPeers, TemplatesAreExpandedWithShellQuoting) {
  EXPECT_EQ(expand_command("tool {input} -o {output} -n {faces} -s {scripts}/x.py", "/a b/in.obj", "it's.obj", 4000, "/s"),
            "tool '/a b/in.obj' -o 'it'\\''s.obj' -n 4000 -s '/s'/x.py");
  const ProcessResult r = run_process({"sh", "-c", expand_command("test {faces} = 12 && test {input} = 'x y'", "x y", "o", 12, "")}, 5.0);
  EXPECT_EQ(r.exit_code, 0);
  const Peer g = make_peer("im=instant-meshes-nope {input} -o {output} -f {faces}");
  EXPECT_EQ(g.name, "im");
  ASSERT_EQ(g.requires_programs.size(), 1u);
  EXPECT_EQ(g.requires_programs[0], "instant-meshes-nope");
  EXPECT_NE(peer_missing_note(g).find("skipped: instant-meshes-nope not found"), std::string::npos);
  EXPECT_EQ(peer_missing_note(make_peer("c=cp {input} {output}")), "");
  EXPECT_THROW(make_peer("x=tool {input}"), core::Error);  // no {output}
  EXPECT_THROW(make_peer("quadriflo"), core::Error);
  EXPECT_EQ(make_peer("quadriflow").requires_programs[0], "blender");
}

}  // namespace
}  // namespace rsp::pipeline::bench
