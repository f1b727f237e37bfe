#include "vine/app/process_loop.hpp"

#include <dirent.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <vector>

#include "vine/bus/typed_channel.hpp"

namespace vine::app {
namespace {

using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};

void onSignal(int) { g_stop = true; }

double microsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

// The health window: what happened since the previous VINE_HEALTH message.
struct HealthWindow {
  Clock::time_point started = Clock::now();
  std::int64_t steps = 0;
  std::int64_t input_steps = 0;
  std::int64_t periodic_steps = 0;
  std::int64_t overruns = 0;
  LatenessHistogram lateness;
};

void publishHealth(bus::MessageBus& bus, const LoopOptions& options, const LoopStatistics& stats,
                   const HealthWindow& window, Clock::time_point run_started, Clock::time_point now) {
  const HealthOptions& h = options.health;
  vine_lcm::process_health_t m{};
  m.utime = wallClockUtime();
  m.process = h.process;
  m.pid = static_cast<std::int32_t>(getpid());
  m.messages_received = stats.messages;
  m.messages_dropped = bus.droppedMessages() + (h.dropped ? h.dropped() : 0);
  m.status = h.status ? h.status() : "ok";
  m.uptime_s = microsBetween(run_started, now) * 1e-6;
  m.nominal_rate_hz = options.rate_hz;
  const double window_s = std::max(1e-6, microsBetween(window.started, now) * 1e-6);
  m.step_rate_hz = static_cast<double>(window.steps) / window_s;
  m.input_steps = window.input_steps;
  m.lateness_mean_us = window.lateness.meanUs();
  m.lateness_p99_us = window.lateness.quantileUs(0.99);
  m.lateness_max_us = window.lateness.maxUs();
  m.real_time_factor = static_cast<double>(window.periodic_steps) / (window_s * options.rate_hz);
  m.overruns = window.overruns;
  m.overruns_total = stats.overruns;
  bus::publish(bus, bus::channels::kHealth, m);
}

// Every thread of this process but the calling one (LCM udpm's receive thread, made when
// the bus subscribed): their kernel thread ids, from /proc/self/task.
std::vector<pid_t> otherThreads() {
  std::vector<pid_t> tids;
  const pid_t self = static_cast<pid_t>(syscall(SYS_gettid));
  DIR* tasks = opendir("/proc/self/task");
  if (!tasks) return tids;
  while (const dirent* entry = readdir(tasks)) {
    const pid_t tid = static_cast<pid_t>(std::atol(entry->d_name));
    if (tid > 0 && tid != self) tids.push_back(tid);
  }
  closedir(tasks);
  return tids;
}

bool useRealtimePriority(pid_t tid, int priority) {
  sched_param param{};
  param.sched_priority = priority;
  return sched_setscheduler(tid, SCHED_FIFO, &param) == 0;
}

bool pinToCpu(pid_t tid, int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(tid, sizeof set, &set) == 0;
}

void lockMemory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::cerr << "warning: mlockall refused (" << std::strerror(errno) << "): memory may page" << std::endl;
  }
}

// The loop's thread first, then the process's other threads: pinned to the same CPU and one
// real-time priority below the loop. Left under normal scheduling on any CPU, a CPU hog
// delays the bus's receive thread while it holds the receive queue's lock that the loop's
// lcm_handle waits for (a priority inversion: the loop stalls for the hog's time slice), and
// delays every message the loop is waiting for. One below, not equal: a flood of messages
// cannot keep the loop from its step (SCHED_FIFO never preempts a thread of equal priority),
// and the receive thread still runs before every normally scheduled program. Threads made
// later by the loop's thread inherit the loop's own policy and CPU.
void applyRealtimeOptions(const LoopOptions& options) {
  if (options.lock_memory) lockMemory();
  const std::vector<pid_t> others = otherThreads();
  if (options.cpu >= 0) {
    if (!pinToCpu(0, options.cpu)) {
      std::cerr << "warning: pinning to CPU " << options.cpu << " refused (" << std::strerror(errno) << ")" << std::endl;
    }
    for (pid_t tid : others) pinToCpu(tid, options.cpu);
  }
  if (options.realtime_priority <= 0) return;
  if (!useRealtimePriority(0, options.realtime_priority)) {
    std::cerr << "warning: realtime priority " << options.realtime_priority << " refused (" << std::strerror(errno)
              << "): normal scheduling" << std::endl;
    return;
  }
  const int helper_priority = options.realtime_priority - 1;
  if (helper_priority < 1) return;  // SCHED_FIFO has no priority 0: left under normal scheduling
  for (pid_t tid : others) useRealtimePriority(tid, helper_priority);
}

}  // namespace

void installStopSignals() {
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool stopRequested() { return g_stop.load(); }
void requestStop() { g_stop = true; }
void clearStopRequest() { g_stop = false; }

std::int64_t wallClockUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void LatenessHistogram::add(double lateness_us) {
  const double clamped = std::max(0.0, lateness_us);
  const int bin = std::min(kBins - 1, static_cast<int>(clamped / kBinUs));
  ++bins_[static_cast<std::size_t>(bin)];
  ++count_;
  sum_us_ += clamped;
  max_us_ = std::max(max_us_, clamped);
}

double LatenessHistogram::quantileUs(double q) const {
  if (count_ == 0) return 0.0;
  const auto rank = static_cast<std::int64_t>(std::ceil(q * static_cast<double>(count_)));
  std::int64_t seen = 0;
  for (int b = 0; b < kBins - 1; ++b) {
    seen += bins_[static_cast<std::size_t>(b)];
    if (seen >= rank) return std::min(max_us_, (b + 1) * kBinUs);
  }
  return max_us_;
}

LoopStatistics runLoop(bus::MessageBus& bus, const LoopOptions& options,
                       const std::function<void(std::int64_t)>& step) {
  prctl(PR_SET_TIMERSLACK, 1UL);  // wake-ups within a microsecond, not the default 50 us
  applyRealtimeOptions(options);
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / options.rate_hz));
  const auto health_period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.health.period_s));
  LoopStatistics stats;
  HealthWindow window;
  const auto run_started = Clock::now();
  auto due = run_started;
  auto health_due = run_started + health_period;
  auto previous = due;
  while (!stopRequested()) {
    // Until the periodic step is due: wait on the bus; an input that is ready steps at once.
    while (!stopRequested()) {
      const auto remaining = std::chrono::duration_cast<std::chrono::microseconds>(due - Clock::now()).count();
      if (remaining <= 0) break;
      const int delivered = bus.dispatchMicros(remaining);
      stats.messages += delivered;
      if (delivered > 0 && options.input_ready && options.input_ready()) {
        step(wallClockUtime());
        ++stats.input_steps;
        ++window.input_steps;
        ++window.steps;
      }
    }
    if (stopRequested()) break;
    const auto started = Clock::now();
    step(wallClockUtime());
    const double lateness_us = microsBetween(due, started);
    stats.lateness.add(lateness_us);
    window.lateness.add(lateness_us);
    stats.max_lateness_us = std::max(stats.max_lateness_us, lateness_us);
    const bool overrun = lateness_us > 1e6 / options.rate_hz;
    stats.overruns += overrun;
    window.overruns += overrun;
    ++window.periodic_steps;
    if (stats.ticks > 0) stats.sum_abs_period_error_us += std::abs(microsBetween(previous, started) - 1e6 / options.rate_hz);
    previous = started;
    ++stats.ticks;
    ++window.steps;
    due += period;
    if (started - due > 10 * period) due = started + period;  // far behind: resynchronise
    if (!options.health.process.empty() && started >= health_due) {
      publishHealth(bus, options, stats, window, run_started, started);
      window = HealthWindow{};
      health_due += health_period;
      if (health_due < started) health_due = started + health_period;
    }
  }
  return stats;
}

LoopStatistics runAtRate(bus::MessageBus& bus, double rate_hz,
                         const std::function<void(std::int64_t)>& step) {
  LoopOptions options;
  options.rate_hz = rate_hz;
  return runLoop(bus, options, step);
}

}  // namespace vine::app
