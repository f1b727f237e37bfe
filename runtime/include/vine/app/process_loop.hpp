#pragma once
// The loop of every Vine process: periodic steps at a fixed rate and, for the nodes that
// answer an input (the tracker on a camera frame, the servo on a feature), a step as soon as
// that input arrives (the bus is waited on with select() between steps, so an arrival wakes
// the loop at once). Once a second the process's health (process_health_t on VINE_HEALTH):
// step rate, lateness of the periodic steps (mean, p99, max), the real-time factor (periodic
// steps made over steps due) and overruns (periodic steps more than one period late),
// messages received and dropped, the node's state; messages dropped counts every subscription
// on the bus, with messages the bus refused (authentication). SIGINT/SIGTERM end it cleanly.
// Time: utime = microseconds since the Unix epoch (LCM's convention), scheduling on the
// steady clock so a wall-clock jump does not stall the loop.
#include <array>
#include <cstdint>
#include <functional>
#include <string>

#include "vine/bus/message_bus.hpp"

namespace vine::app {

/// Installs SIGINT/SIGTERM handlers that request a stop (idempotent).
void installStopSignals();
bool stopRequested();
void requestStop();
void clearStopRequest();  // for tests that run several loops in one process

std::int64_t wallClockUtime();

/// Lateness of periodic steps (how late a step started after its due time) in a fixed
/// histogram of 10 us bins up to 50 ms (no allocation per step).
class LatenessHistogram {
 public:
  void add(double lateness_us);
  void reset() { *this = LatenessHistogram{}; }
  std::int64_t count() const { return count_; }
  double meanUs() const { return count_ > 0 ? sum_us_ / static_cast<double>(count_) : 0.0; }
  double maxUs() const { return max_us_; }
  /// The q-quantile (upper edge of its bin; the maximum if it lies in the overflow bin).
  double quantileUs(double q) const;

 private:
  static constexpr int kBins = 5000;
  static constexpr double kBinUs = 10.0;
  std::array<std::int32_t, kBins> bins_{};
  std::int64_t count_ = 0;
  double sum_us_ = 0.0;
  double max_us_ = 0.0;
};

struct LoopStatistics {
  std::int64_t ticks = 0;          // periodic steps
  std::int64_t input_steps = 0;    // steps on input arrival
  std::int64_t messages = 0;       // delivered by the bus
  std::int64_t overruns = 0;       // periodic steps that started more than one period late
  double max_lateness_us = 0.0;    // periodic steps, whole run
  double sum_abs_period_error_us = 0.0;
  LatenessHistogram lateness;      // periodic steps, whole run
};

/// What the process reports on VINE_HEALTH once a second.
struct HealthOptions {
  std::string process;                     // e.g. "vine-valves"; empty: no health messages
  /// Drops that are not bus messages (a serial link's bad frames), cumulative: added to every
  /// subscription's drops and the bus's rejections (MessageBus::droppedMessages).
  std::function<std::int64_t()> dropped;
  std::function<std::string()> status;     // the node's state ("ok", "holding", ...)
  double period_s = 1.0;
};

struct LoopOptions {
  double rate_hz = 100.0;                  // periodic steps
  /// Optional: checked after every dispatch; true steps the node at once.
  std::function<bool()> input_ready;
  HealthOptions health;
  /// > 0: SCHED_FIFO at this priority (1..99) for the loop's thread, so other work on the
  /// machine does not delay its steps (the valve loop's jitter; needs root or CAP_SYS_NICE,
  /// else a warning and normal scheduling), and one below it for the process's other threads
  /// (LCM udpm's receive thread: no priority inversion on its queue's lock, no flood keeps the
  /// loop from its step). 0: normal scheduling.
  int realtime_priority = 0;
  /// Before the loop: lock the process's memory (mlockall, so no page fault stalls a step;
  /// needs root or CAP_IPC_LOCK, else a warning).
  bool lock_memory = false;
  /// >= 0: pin the loop's thread, and the process's other threads, to this CPU
  /// (sched_setaffinity; a warning if refused).
  int cpu = -1;
};

/// A process behind real time: a health window's real-time factor below this.
inline constexpr double kBehindRealTimeFactor = 0.95;

/// Runs `step(now_utime)` periodically and on input (see LoopOptions) until a stop is
/// requested; the bus's handlers run on this thread. Returns the loop's timing statistics.
LoopStatistics runLoop(bus::MessageBus& bus, const LoopOptions& options,
                       const std::function<void(std::int64_t now_utime)>& step);

/// runLoop with periodic steps only and no health messages.
LoopStatistics runAtRate(bus::MessageBus& bus, double rate_hz,
                         const std::function<void(std::int64_t now_utime)>& step);

}  // namespace vine::app
