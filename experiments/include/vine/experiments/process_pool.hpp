#pragma once
// A pool of child processes for sweeps (`vine evaluate`): at most `parallel` commands at a
// time, each in its own process group with its stdout and stderr in files, killed (SIGTERM,
// then SIGKILL) when it overruns its timeout. Written by hand: no library the project uses
// runs processes (Boost.Process is not a dependency), and a sweep needs only fork/exec, a
// deadline and waitpid (about a hundred lines, the same calls as the launcher's).
#include <functional>
#include <string>
#include <vector>

namespace vine::experiments {

struct ProcessJob {
  std::vector<std::string> argv;  // argv[0] an executable path (no PATH search)
  std::string stdout_path, stderr_path;
  double timeout_s = 0.0;         // 0: none
};

struct ProcessOutcome {
  enum class Kind { kExited, kSignalled, kTimedOut, kNotStarted };
  Kind kind = Kind::kNotStarted;
  int exit_status = -1;  // kExited
  int signal = 0;        // kSignalled
  double wall_s = 0.0;
  std::string error;     // kNotStarted: why (fork or exec failed)
};

/// "exit status 1", "killed by signal 11 (Segmentation fault)", "timed out after 300 s", ...
std::string describeOutcome(const ProcessOutcome& outcome, double timeout_s);

/// Runs every job; `on_done(index, outcome)` as each ends (in the calling thread). Returns
/// early, after killing the running jobs (not reported), when `stop()` returns true (polled
/// about every 20 ms; may be empty).
void runProcessPool(const std::vector<ProcessJob>& jobs, int parallel,
                    const std::function<void(std::size_t, const ProcessOutcome&)>& on_done,
                    const std::function<bool()>& stop = {});

/// The argv as one POSIX shell command line (single-quoted where needed).
std::string shellCommandLine(const std::vector<std::string>& argv);

}  // namespace vine::experiments
