#include "vine/app/process_loop.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <thread>

namespace vine::app {
namespace {

std::atomic<bool> g_stop{false};

void onSignal(int) { g_stop = true; }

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

std::int64_t wallClockUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

LoopStatistics runAtRate(bus::MessageBus& bus, double rate_hz,
                         const std::function<void(std::int64_t)>& step) {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  LoopStatistics stats;
  auto due = Clock::now();
  auto previous = due;
  while (!stopRequested()) {
    // Dispatch until the tick is due; sleep-free waiting inside LCM's select.
    while (true) {
      const auto remaining = std::chrono::duration_cast<std::chrono::microseconds>(due - Clock::now()).count();
      if (remaining <= 0 || stopRequested()) break;
      if (bus.dispatch(static_cast<int>(std::max<std::int64_t>(0, remaining / 1000))) == 0 && remaining < 1000) {
        std::this_thread::sleep_until(due);
      }
    }
    const auto started = Clock::now();
    step(wallClockUtime());
    const double lateness_us = std::chrono::duration<double, std::micro>(started - due).count();
    stats.max_lateness_us = std::max(stats.max_lateness_us, lateness_us);
    if (stats.ticks > 0) {
      const double period_us = std::chrono::duration<double, std::micro>(started - previous).count();
      stats.sum_abs_period_error_us += std::abs(period_us - 1e6 / rate_hz);
    }
    previous = started;
    ++stats.ticks;
    due += period;
    if (started - due > 10 * period) due = started + period;  // far behind: resynchronise
  }
  return stats;
}

}  // namespace vine::app
