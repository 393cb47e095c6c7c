#pragma once
// What a piece of work costs in memory and time, measured in a child process: its peak resident
// set above what the test process already had, and its wall time. Used by the tests that bound the
// cost of hostile input (a header that announces a huge problem, a large but trivial QP); a child
// keeps those peaks out of the test process and apart from the other tests.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <string>

namespace frugal::testing {

struct ChildCost {
  bool ok = false;         // the work returned true without throwing, and the child exited normally
  long extra_peak_kb = 0;  // the child's peak RSS minus the parent's RSS at the fork
  double seconds = 0;      // wall time of the child
  std::string error;       // what() of an exception thrown by the work, if any
};

inline long current_rss_kb() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return 0;
  char line[256];
  long kb = 0;
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, "VmRSS:", 6) == 0) kb = std::atol(line + 6);
  std::fclose(f);
  return kb;
}

// Runs work() in a forked child. The child writes an exception's message (at most 4 KB) to a pipe.
inline ChildCost run_in_child(const std::function<bool()>& work) {
  ChildCost c;
  int fds[2];
  if (::pipe(fds) != 0) return c;
  const long base_kb = current_rss_kb();
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    int code = 1;
    try {
      code = work() ? 0 : 1;
    } catch (const std::exception& e) {
      const std::string msg = e.what();
      const auto unused = ::write(fds[1], msg.data(), std::min<std::size_t>(msg.size(), 4096));
      (void)unused;
      code = 3;
    }
    ::close(fds[1]);
    ::_exit(code);
  }
  ::close(fds[1]);
  char buf[4096];
  ssize_t got;
  while ((got = ::read(fds[0], buf, sizeof buf)) > 0) c.error.append(buf, static_cast<std::size_t>(got));
  ::close(fds[0]);
  int status = 0;
  rusage ru{};
  ::wait4(pid, &status, 0, &ru);
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  c.extra_peak_kb = ru.ru_maxrss - base_kb;
  return c;
}

}  // namespace frugal::testing
