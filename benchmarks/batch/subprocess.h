// Runs one command as a child process with a wall-clock limit (crash isolation for rsp-bench):
// fork + execvp in its own process group, polled with wait4 so the rusage (peak RSS, CPU time) of
// the child and its waited-for descendants is kept; on timeout the whole group gets SIGKILL.
#pragma once
#include <string>
#include <vector>

namespace rsp::pipeline::bench {

struct ProcessResult {
  bool started = false;      // false: fork or exec failed (message in `error`)
  bool timed_out = false;    // killed after the time limit
  bool signaled = false;     // terminated by a signal (includes the timeout kill)
  int exit_code = -1;        // exit status when it exited normally, else -1
  int signal = 0;            // terminating signal when signaled
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;  // user + system of the child (and its waited-for descendants)
  double peak_rss_mb = 0.0;  // ru_maxrss of wait4, MiB
  std::string error;
};

// argv[0] is looked up on PATH. stdout and stderr of the child go to log_path (truncated; empty:
// inherited). time_limit_seconds <= 0: no limit.
ProcessResult run_process(const std::vector<std::string>& argv, double time_limit_seconds,
                          const std::string& log_path = "");

// One line for a progress message or a failure row: "exit 1", "killed by signal 11 (SIGSEGV)",
// "time limit 2.0 s exceeded", "could not start: ...".
std::string describe(const ProcessResult& r, double time_limit_seconds);

// True when `program` (a path, or a name on PATH) is an executable file.
bool executable_available(const std::string& program);

}  // namespace rsp::pipeline::bench
