#include "benchmarks/batch/subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <thread>

namespace rsp::pipeline::bench {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv, double time_limit_seconds,
                          const std::string& log_path) {
  ProcessResult r;
  if (argv.empty()) {
    r.error = "empty command";
    return r;
  }
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  int log_fd = -1;
  if (!log_path.empty()) {
    log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0) {
      r.error = "cannot open log " + log_path + ": " + std::strerror(errno);
      return r;
    }
  }
  // A pipe closed on exec tells the parent whether execvp succeeded.
  int status_pipe[2];
  if (::pipe2(status_pipe, O_CLOEXEC) != 0) {
    r.error = std::string("pipe: ") + std::strerror(errno);
    if (log_fd >= 0) ::close(log_fd);
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) {
    r.error = std::string("fork: ") + std::strerror(errno);
    ::close(status_pipe[0]);
    ::close(status_pipe[1]);
    if (log_fd >= 0) ::close(log_fd);
    return r;
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    if (log_fd >= 0) {
      ::dup2(log_fd, 1);
      ::dup2(log_fd, 2);
    }
    ::execvp(cargv[0], cargv.data());
    const int err = errno;
    (void)!::write(status_pipe[1], &err, sizeof err);
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also in the parent, so the kill below cannot race the child's setpgid
  ::close(status_pipe[1]);
  if (log_fd >= 0) ::close(log_fd);
  int exec_errno = 0;
  const bool exec_failed = ::read(status_pipe[0], &exec_errno, sizeof exec_errno) == sizeof exec_errno;
  ::close(status_pipe[0]);

  int status = 0;
  struct rusage ru {};
  auto sleep = std::chrono::milliseconds(2);
  for (;;) {
    const pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) {
      r.error = std::string("wait4: ") + std::strerror(errno);
      return r;
    }
    if (time_limit_seconds > 0 && !r.timed_out && seconds_since(t0) > time_limit_seconds) {
      r.timed_out = true;
      ::kill(-pid, SIGKILL);  // the whole group: a shell's children too
      ::kill(pid, SIGKILL);
    }
    std::this_thread::sleep_for(sleep);
    if (sleep < std::chrono::milliseconds(50)) sleep *= 2;
  }
  if (r.timed_out) ::kill(-pid, SIGKILL);  // leftovers of the group
  r.wall_seconds = seconds_since(t0);
  r.cpu_seconds = ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec +
                  1e-6 * ru.ru_stime.tv_usec;
  r.peak_rss_mb = ru.ru_maxrss / 1024.0;  // Linux: KiB
  if (exec_failed) {
    r.error = "could not start " + argv[0] + ": " + std::strerror(exec_errno);
    return r;
  }
  r.started = true;
  if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.signaled = true;
    r.signal = WTERMSIG(status);
  }
  return r;
}

std::string describe(const ProcessResult& r, double time_limit_seconds) {
  std::ostringstream s;
  if (!r.started) {
    s << (r.error.empty() ? "could not start" : r.error);
  } else if (r.timed_out) {
    s << "time limit " << time_limit_seconds << " s exceeded (killed after " << r.wall_seconds << " s)";
  } else if (r.signaled) {
    s << "killed by signal " << r.signal << " (" << ::strsignal(r.signal) << ")";
  } else {
    s << "exit " << r.exit_code;
  }
  return s.str();
}

bool executable_available(const std::string& program) {
  if (program.empty()) return false;
  if (program.find('/') != std::string::npos) return ::access(program.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string p = (dir.empty() ? "." : dir) + "/" + program;
    struct stat st {};
    if (::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0) return true;
  }
  return false;
}

}  // namespace rsp::pipeline::bench
