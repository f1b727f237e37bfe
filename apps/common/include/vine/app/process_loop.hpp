#pragma once
// The loop of every Vine process: a fixed-rate tick that dispatches the bus until the next
// tick is due, then steps the node with the current time; SIGINT/SIGTERM end it cleanly.
// Time: utime = microseconds since the Unix epoch (LCM's convention), scheduling on the
// steady clock so a wall-clock jump does not stall the loop.
#include <cstdint>
#include <functional>

#include "vine/bus/message_bus.hpp"

namespace vine::app {

/// Installs SIGINT/SIGTERM handlers that request a stop (idempotent).
void installStopSignals();
bool stopRequested();
void requestStop();

std::int64_t wallClockUtime();

struct LoopStatistics {
  std::int64_t ticks = 0;
  double max_lateness_us = 0.0;  // how late a tick started after its due time
  double sum_abs_period_error_us = 0.0;
};

/// Runs `step(now_utime)` at `rate_hz` until a stop is requested; between ticks the bus is
/// dispatched (its handlers run on this thread). Returns the loop's timing statistics.
LoopStatistics runAtRate(bus::MessageBus& bus, double rate_hz,
                         const std::function<void(std::int64_t now_utime)>& step);

}  // namespace vine::app
