#include "vine/experiments/process_pool.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

#include "vine/number_text.hpp"

namespace vine::experiments {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kTermGraceS = 2.0;  // SIGTERM, then SIGKILL this much later

struct Running {
  std::size_t index = 0;
  pid_t pid = -1;
  Clock::time_point started;
  bool terminated = false;   // SIGTERM sent for the timeout
  Clock::time_point terminated_at;
};

void redirect(const std::string& path, int fd) {
  const int file = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (file < 0) return;
  dup2(file, fd);
  close(file);
}

/// fork + execv with its own process group (a terminal's Ctrl-C reaches the sweep only,
/// which stops the children itself); -1 if fork failed.
pid_t spawn(const ProcessJob& job) {
  std::vector<char*> args;
  for (const std::string& a : job.argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid != 0) return pid;
  setpgid(0, 0);
  if (!job.stdout_path.empty()) redirect(job.stdout_path, STDOUT_FILENO);
  if (!job.stderr_path.empty()) redirect(job.stderr_path, STDERR_FILENO);
  execv(args[0], args.data());
  std::fprintf(stderr, "cannot start %s: %s\n", args[0], std::strerror(errno));
  _exit(127);
}

double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void killGroup(pid_t pid, int signal_number) { kill(-pid, signal_number); }

}  // namespace

std::string describeOutcome(const ProcessOutcome& o, double timeout_s) {
  switch (o.kind) {
    case ProcessOutcome::Kind::kExited: return "exit status " + std::to_string(o.exit_status);
    case ProcessOutcome::Kind::kSignalled:
      return "killed by signal " + std::to_string(o.signal) + " (" + strsignal(o.signal) + ")";
    case ProcessOutcome::Kind::kTimedOut: return "timed out after " + formatNumber(timeout_s) + " s";
    case ProcessOutcome::Kind::kNotStarted: return "not started: " + o.error;
  }
  return "unknown";
}

void runProcessPool(const std::vector<ProcessJob>& jobs, int parallel,
                    const std::function<void(std::size_t, const ProcessOutcome&)>& on_done,
                    const std::function<bool()>& stop) {
  std::vector<Running> running;
  std::size_t next = 0;
  while (next < jobs.size() || !running.empty()) {
    if (stop && stop()) {
      for (const Running& r : running) killGroup(r.pid, SIGKILL);
      for (const Running& r : running) waitpid(r.pid, nullptr, 0);
      return;
    }
    while (next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      Running r;
      r.index = next;
      r.pid = spawn(jobs[next]);
      r.started = Clock::now();
      if (r.pid < 0) {
        ProcessOutcome failed;
        failed.error = std::string("fork failed: ") + std::strerror(errno);
        on_done(next++, failed);
        continue;
      }
      running.push_back(r);
      ++next;
    }
    for (std::size_t i = 0; i < running.size();) {
      Running& r = running[i];
      const ProcessJob& job = jobs[r.index];
      int status = 0;
      if (waitpid(r.pid, &status, WNOHANG) == r.pid) {
        ProcessOutcome o;
        o.wall_s = secondsSince(r.started);
        if (r.terminated) {
          o.kind = ProcessOutcome::Kind::kTimedOut;
        } else if (WIFEXITED(status)) {
          o.kind = ProcessOutcome::Kind::kExited;
          o.exit_status = WEXITSTATUS(status);
        } else {
          o.kind = ProcessOutcome::Kind::kSignalled;
          o.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
        }
        const std::size_t index = r.index;
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
        on_done(index, o);
        continue;
      }
      if (job.timeout_s > 0.0 && !r.terminated && secondsSince(r.started) > job.timeout_s) {
        killGroup(r.pid, SIGTERM);
        r.terminated = true;
        r.terminated_at = Clock::now();
      } else if (r.terminated && secondsSince(r.terminated_at) > kTermGraceS) {
        killGroup(r.pid, SIGKILL);
      }
      ++i;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string shellCommandLine(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) {
    if (!line.empty()) line += ' ';
    const bool plain = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                         "0123456789_-+=/.,:@%") == std::string::npos;
    if (plain) {
      line += a;
      continue;
    }
    line += '\'';
    for (char c : a) line += c == '\'' ? std::string("'\\''") : std::string(1, c);
    line += '\'';
  }
  return line;
}

}  // namespace vine::experiments
