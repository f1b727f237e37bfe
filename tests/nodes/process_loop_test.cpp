// The process loop (runtime/include/vine/app/process_loop.hpp): periodic steps at the rate, a step at once
// when an input arrives (input_ready), health on VINE_HEALTH with step rate and lateness; the
// lateness histogram's statistics. In-memory bus.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "vine/app/process_loop.hpp"
#include "vine/bus/typed_channel.hpp"

namespace vine::app {
namespace {

TEST(LatenessHistogram, MeanQuantileAndMaximum) {
  LatenessHistogram h;
  EXPECT_EQ(h.quantileUs(0.99), 0.0);
  for (int us = 1; us <= 100; ++us) h.add(us);
  EXPECT_EQ(h.count(), 100);
  EXPECT_DOUBLE_EQ(h.meanUs(), 50.5);
  EXPECT_DOUBLE_EQ(h.maxUs(), 100.0);
  EXPECT_DOUBLE_EQ(h.quantileUs(0.99), 100.0);  // 99 lies in the 10 us bin [90, 100)
  EXPECT_GE(h.quantileUs(0.5), 50.0);
  EXPECT_LE(h.quantileUs(0.5), 60.0);
  h.add(1e6);  // beyond the last bin: the maximum
  EXPECT_DOUBLE_EQ(h.quantileUs(1.0), 1e6);
  h.add(-5.0);  // early counts as on time
  EXPECT_EQ(h.count(), 102);
  h.reset();
  EXPECT_EQ(h.count(), 0);
}

TEST(ProcessLoop, StepsAtOnceOnInputAndPublishesHealth) {
  clearStopRequest();
  bus::InMemoryBus bus;
  bool pending = false;
  bus::Subscription<vine_lcm::growth_command_t> input(bus, "IN", [&](const vine_lcm::growth_command_t&) { pending = true; });
  std::vector<vine_lcm::process_health_t> health;
  bus::Subscription<vine_lcm::process_health_t> health_sub(bus, bus::channels::kHealth,
                                                           [&](const vine_lcm::process_health_t& m) { health.push_back(m); });
  LoopOptions options;
  options.rate_hz = 200.0;
  options.input_ready = [&] { return pending; };
  options.health = {"vine-test", [] { return std::int64_t{3}; }, [] { return std::string("fine"); }, 0.05};
  int periodic = 0, on_input = 0, published = 0;
  bool expect_input = false;
  const LoopStatistics stats = runLoop(bus, options, [&](std::int64_t) {
    if (pending) {  // the step right after the input arrived, not the next periodic one
      EXPECT_TRUE(expect_input);
      pending = expect_input = false;
      ++on_input;
      return;
    }
    ++periodic;
    if (periodic % 5 == 0) {  // an input arrives between periodic steps
      bus::publish(bus, "IN", vine_lcm::growth_command_t{});
      ++published;
      expect_input = true;
    }
    if (periodic == 60) requestStop();
  });
  clearStopRequest();
  EXPECT_EQ(stats.ticks, 60);
  EXPECT_EQ(stats.input_steps, published - 1);  // the last input arrives after the stop
  EXPECT_EQ(on_input, published - 1);
  EXPECT_EQ(stats.lateness.count(), 60);
  ASSERT_GE(health.size(), 3u);
  const vine_lcm::process_health_t& h = health.back();
  EXPECT_EQ(h.process, "vine-test");
  EXPECT_EQ(h.status, "fine");
  EXPECT_EQ(h.messages_dropped, 3);
  EXPECT_GT(h.messages_received, 0);
  EXPECT_EQ(h.nominal_rate_hz, 200.0);
  EXPECT_GT(h.step_rate_hz, 150.0);
  EXPECT_GT(h.input_steps, 0);
  EXPECT_GE(h.lateness_max_us, h.lateness_p99_us);
  EXPECT_GT(h.real_time_factor, 0.75);  // keeping up (a loaded test machine may lose a few steps)
  EXPECT_LE(h.real_time_factor, 1.1);
  EXPECT_GE(h.overruns_total, h.overruns);
}

// A step that takes three periods: the loop falls behind the wall clock (resynchronising
// skips steps), and health says so: a real-time factor well below 1 and every step an overrun.
TEST(ProcessLoop, HealthReportsARealTimeFactorBelowOneAndOverrunsWhenStepsTakeTooLong) {
  clearStopRequest();
  bus::InMemoryBus bus;
  std::vector<vine_lcm::process_health_t> health;
  bus::Subscription<vine_lcm::process_health_t> health_sub(bus, bus::channels::kHealth,
                                                           [&](const vine_lcm::process_health_t& m) { health.push_back(m); });
  LoopOptions options;
  options.rate_hz = 200.0;  // 5 ms
  options.health = {"vine-slow", {}, {}, 0.2};
  int steps = 0;
  const LoopStatistics stats = runLoop(bus, options, [&](std::int64_t) {
    std::this_thread::sleep_for(std::chrono::milliseconds(15));
    bus.dispatch(0);
    if (++steps == 60) requestStop();
  });
  clearStopRequest();
  ASSERT_GE(health.size(), 2u);
  const vine_lcm::process_health_t& h = health.back();
  EXPECT_LT(h.real_time_factor, kBehindRealTimeFactor);
  EXPECT_LT(h.real_time_factor, 0.45);  // one step per 15 ms against one per 5 ms due
  EXPECT_GT(h.overruns, 0);
  EXPECT_GT(stats.overruns, 30);
  EXPECT_EQ(h.overruns_total, health.back().overruns_total);
}

// messages_dropped on VINE_HEALTH is every subscription's drops on the process's bus (here a
// malformed emergency vent and calibration, which no node's own count included before), plus
// the drops that are not bus messages (HealthOptions::dropped).
TEST(ProcessLoop, HealthCountsEverySubscriptionsDrops) {
  clearStopRequest();
  bus::InMemoryBus bus;
  bus::Subscription<vine_lcm::emergency_vent_t> vents(bus, bus::channels::kEmergencyVent, [](const vine_lcm::emergency_vent_t&) {});
  bus::Subscription<vine_lcm::jacobian_calibration_t> calibrations(bus, bus::channels::kJacobianCalibration,
                                                                   [](const vine_lcm::jacobian_calibration_t&) {});
  std::vector<vine_lcm::process_health_t> health;
  bus::Subscription<vine_lcm::process_health_t> health_sub(bus, bus::channels::kHealth,
                                                           [&](const vine_lcm::process_health_t& m) { health.push_back(m); });
  const std::vector<std::uint8_t> garbage = {9, 8, 7, 6, 5, 4, 3, 2, 1, 0, 1, 2};
  for (int k = 0; k < 3; ++k) bus.publishRaw(bus::channels::kEmergencyVent, garbage.data(), garbage.size());
  for (int k = 0; k < 2; ++k) bus.publishRaw(bus::channels::kJacobianCalibration, garbage.data(), garbage.size());
  LoopOptions options;
  options.rate_hz = 200.0;
  options.health = {"vine-test", [] { return std::int64_t{1}; }, nullptr, 0.02};
  int steps = 0;
  runLoop(bus, options, [&](std::int64_t) {
    if (++steps == 20) requestStop();
  });
  clearStopRequest();
  ASSERT_FALSE(health.empty());
  EXPECT_EQ(health.back().messages_dropped, 3 + 2 + 1);
}

// The loop's real-time options reach the process's other threads (in a process, LCM udpm's
// receive thread, which holds the receive queue's lock the loop's handle waits for): pinned to
// the loop's CPU and SCHED_FIFO one priority below the loop. Below, not equal: the other
// thread here spins without end (a flood on the bus) and the loop still takes its steps
// (SCHED_FIFO never preempts a thread of equal priority: the loop would wait for ever). In a
// child process, since the options change the whole process; alarm() ends a stuck child.
// Needs SCHED_FIFO (root or CAP_SYS_NICE), else skipped.
TEST(ProcessLoop, RealtimeOptionsReachTheOtherThreadsOneBelowTheLoop) {
  sched_param probe{};
  probe.sched_priority = 1;
  if (sched_setscheduler(0, SCHED_FIFO, &probe) != 0) GTEST_SKIP() << "SCHED_FIFO refused (needs root or CAP_SYS_NICE)";
  sched_param normal{};
  sched_setscheduler(0, SCHED_OTHER, &normal);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    alarm(10);
    std::atomic<pid_t> spinner{0};
    std::atomic<bool> done{false};
    std::thread flood([&] {
      spinner = static_cast<pid_t>(syscall(SYS_gettid));
      while (!done) {
      }
    });
    while (spinner == 0) std::this_thread::yield();
    bus::LcmBus bus("memq://");  // waits in select() between steps, as on udpm
    LoopOptions options;
    options.rate_hz = 500.0;
    options.realtime_priority = 5;
    options.cpu = 0;
    int code = 0, steps = 0;
    runLoop(bus, options, [&](std::int64_t) {
      if (++steps < 50) return;
      sched_param loop{}, other{};
      sched_getparam(0, &loop);
      sched_getparam(spinner, &other);
      cpu_set_t cpus;
      sched_getaffinity(spinner, sizeof cpus, &cpus);
      if (sched_getscheduler(0) != SCHED_FIFO || loop.sched_priority != 5) code |= 1;
      if (sched_getscheduler(spinner) != SCHED_FIFO || other.sched_priority != 4) code |= 2;
      if (CPU_COUNT(&cpus) != 1 || !CPU_ISSET(0, &cpus)) code |= 4;
      requestStop();
    });
    done = true;
    flood.join();
    _exit(code);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "the loop did not take its 50 steps beside a spinning thread (signal "
                                 << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << ")";
  EXPECT_EQ(WEXITSTATUS(status) & 1, 0) << "the loop's thread is not SCHED_FIFO 5";
  EXPECT_EQ(WEXITSTATUS(status) & 2, 0) << "the other thread is not SCHED_FIFO 4 (one below the loop)";
  EXPECT_EQ(WEXITSTATUS(status) & 4, 0) << "the other thread is not pinned to the loop's CPU 0";
}

}  // namespace
}  // namespace vine::app
