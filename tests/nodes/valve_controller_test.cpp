// The valve controller as the system relies on it: PI tracking, limits, watchdog hold then
// vent, emergency vent, dropped and malformed commands, stale sensors, and the serial
// backend against a fake board on a pseudo-terminal.
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <cmath>
#include <thread>
#include <random>

#include "node_rigs.hpp"
#include "support/fake_pneumatics.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"
#include "vine/nodes/serial_valve_backend.hpp"
#include "vine/nodes/sim_valve_backend.hpp"
#include "vine/nodes/valve_controller.hpp"

namespace vine::nodes {
namespace {

using testing::ValveRig;
using vine_lcm::pressure_state_t;
constexpr std::int64_t kPeriodUs = testing::kValvePeriodUs;

TEST(ValveController, TracksSetPointsWithPi) {
  ValveRig rig;
  rig.run(3.0, [&] { rig.command(5.0, 0.0, 2.0, 10.0); });
  EXPECT_NEAR(rig.plant.pressure_kpa[0], 5.0, 0.05);
  EXPECT_NEAR(rig.plant.pressure_kpa[1], 0.0, 0.05);
  EXPECT_NEAR(rig.plant.pressure_kpa[2], 2.0, 0.05);
  EXPECT_NEAR(rig.plant.pressure_kpa[3], 10.0, 0.1);
  EXPECT_EQ(rig.last_state.watchdog, pressure_state_t::WATCHDOG_OK);
  // State at >= 100 Hz: 3 s gives >= 300 messages.
  EXPECT_GE(rig.state_count, 300);
  EXPECT_EQ(rig.last_state.setpoint_spam_pressure_kpa[0], 5.0);
}

TEST(ValveController, ClampsOutOfRangeCommandsAndFlagsThem) {
  ValveRig rig;
  rig.run(4.0, [&] { rig.command(50.0, -3.0, 13.8, 99.0); });
  EXPECT_EQ(rig.last_state.setpoint_spam_pressure_kpa[0], 13.8);
  EXPECT_EQ(rig.last_state.setpoint_spam_pressure_kpa[1], 0.0);
  EXPECT_EQ(rig.last_state.setpoint_main_tube_pressure_kpa, 20.7);
  EXPECT_TRUE(rig.last_state.faults & pressure_state_t::FAULT_CLAMPED);
  EXPECT_GT(rig.last_state.commands_clamped, 0);
  EXPECT_LE(rig.max_spam_kpa, 13.8 + 0.05);  // never above the limit (PI overshoot included)
}

TEST(ValveController, SilentStreamHoldsThenVentsAndStopsGrowth) {
  ValveRig rig;
  rig.run(2.0, [&] { rig.command(6.0, 0.0, 0.0); });
  rig.run(0.2);
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kOk);
  rig.run(0.1);  // 300 ms silent
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kHolding);
  EXPECT_NEAR(rig.plant.pressure_kpa[0], 6.0, 0.1);  // held
  const int stops_before = rig.growth_stops;
  rig.run(0.75);  // 1.05 s silent
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kVented);
  EXPECT_EQ(rig.growth_stops, stops_before + 1);
  rig.run(1.5);
  EXPECT_LT(rig.plant.pressure_kpa[0], 0.1);                         // sPAMs vented
  EXPECT_LE(rig.controller.state().setpoint_main_tube_kpa, 5.0);     // below eversion
  rig.run(0.5, [&] { rig.command(3.0, 0.0, 0.0); });                 // a new command resumes
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kOk);
}

TEST(ValveController, NonFiniteCommandsAreDroppedCountedAndDoNotFeedTheWatchdog) {
  ValveRig rig;
  rig.run(1.0, [&] { rig.command(4.0, 0.0, 0.0); });
  rig.run(1.2, [&] { rig.command(NAN, 1.0, 1.0); });
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kVented);
  EXPECT_GT(rig.last_state.commands_dropped, 30);
  EXPECT_EQ(rig.controller.state().setpoint_spam_kpa[1], 0.0);  // never applied
}

// Every non-finite value in any field: dropped, counted, never applied, and the stream of
// them is as silent as no stream (hold after hold_after_ms, vent after vent_after_ms).
TEST(ValveController, EveryNonFiniteFieldIsDroppedAndFeedsNoWatchdog) {
  const double bad_values[] = {NAN, INFINITY, -INFINITY};
  for (int field = 0; field < 4; ++field) {
    for (double bad : bad_values) {
      SCOPED_TRACE("field " + std::to_string(field) + " = " + std::to_string(bad));
      ValveRig rig;
      rig.run(1.0, [&] { rig.command(4.0, 2.0, 0.0, 10.0); });
      const std::int64_t accepted = rig.controller.state().commands_accepted;
      auto bad_command = [&] {
        double v[4] = {1.0, 1.0, 1.0, 12.0};
        v[field] = bad;
        rig.command(v[0], v[1], v[2], v[3]);
      };
      rig.run(0.3, bad_command);
      EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kHolding);
      EXPECT_EQ(rig.controller.state().setpoint_spam_kpa[0], 4.0);  // the last good one, held
      EXPECT_EQ(rig.controller.state().setpoint_main_tube_kpa, 10.0);
      rig.run(0.8, bad_command);
      EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kVented);
      EXPECT_EQ(rig.controller.state().commands_accepted, accepted);
      EXPECT_EQ(rig.last_state.commands_dropped, rig.controller.inputsDropped());
      EXPECT_GE(rig.last_state.commands_dropped, 30);
      EXPECT_EQ(rig.last_state.commands_clamped, 0);  // dropped, never clamped
      EXPECT_EQ(rig.growth_stops, 1);
    }
  }
}

TEST(ValveController, ClampsEachLimitSeparatelyAndClearsTheFlag) {
  ValveRig rig;
  rig.run(1.0, [&] { rig.command(13.9, 0.0, 0.0, -5.0); });  // just above the sPAM limit
  EXPECT_EQ(rig.controller.state().setpoint_spam_kpa[0], 13.8);
  EXPECT_EQ(rig.controller.state().setpoint_main_tube_kpa, 0.0);
  EXPECT_TRUE(rig.last_state.faults & pressure_state_t::FAULT_CLAMPED);
  rig.run(1.0, [&] { rig.command(0.0, 0.0, 0.0, 20.0); });  // 20 kPa: above the sPAMs', within the main tube's
  EXPECT_EQ(rig.controller.state().setpoint_main_tube_kpa, 20.0);
  EXPECT_FALSE(rig.last_state.faults & pressure_state_t::FAULT_CLAMPED);
  const std::int64_t clamped = rig.last_state.commands_clamped;
  EXPECT_GT(clamped, 25);
  rig.run(0.5, [&] { rig.command(2.0, 2.0, 2.0, 10.0); });
  EXPECT_EQ(rig.last_state.commands_clamped, clamped);
  EXPECT_LE(rig.max_setpoint_kpa, 13.8);  // no published set-point ever above the limit
}

// A set-point falling faster than the chamber can vent (venting slows near ambient), then
// rising past the pressure: the integral wound up by the fall must not keep venting a chamber
// that is now below its set-point (the lag this caused made the Fig. 17 step miss its 2 s).
struct Reversal {
  int venting_below = 0;     // steps venting while 0.12 kPa or more below the set-point
  double final_error_kpa = 0.0;
};

Reversal fallThenRise(const ValveControllerOptions& options) {
  ValveRig rig(options);
  rig.run(2.0, [&] { rig.command(1.0, 0.0, 0.0); });
  const std::int64_t t0 = rig.now;
  auto setpoint = [&] {
    const double t = (rig.now - t0) * 1e-6;
    return t < 1.2 ? 1.0 - 0.6 * t : 0.28 + 0.4 * (t - 1.2);  // down to 0.28 in 1.2 s, up past it
  };
  Reversal r;
  rig.run(2.2, [&] { rig.command(setpoint(), 0.0, 0.0); },
          [&] { r.venting_below += setpoint() - rig.plant.pressure_kpa[0] > 0.12 && rig.drive.spam[0] < 0.0; });
  r.final_error_kpa = std::abs(rig.plant.pressure_kpa[0] - setpoint());
  return r;
}

TEST(ValveController, AnIntegralWoundUpByAFastFallDoesNotFightTheRise) {
  const Reversal reset = fallThenRise(ValveRig::options());
  ValveControllerOptions keep = ValveRig::options();
  keep.spam_gains.integral_reset_kpa = 1e9;  // never drop the integral (the law before)
  const Reversal kept = fallThenRise(keep);
  std::cout << "steps venting 0.12 kPa or more below the set-point: " << reset.venting_below << " (integral kept: "
            << kept.venting_below << "); final error " << reset.final_error_kpa << " kPa (kept: " << kept.final_error_kpa << ")\n";
  EXPECT_EQ(reset.venting_below, 0);
  EXPECT_LT(reset.final_error_kpa, 0.1);  // tracking the rise again
  EXPECT_GT(kept.venting_below, 50);      // the case is real: the old law vents for 0.1 s or more
}

TEST(ValveController, EmergencyVentActsAtOnceAndNeedsAReset) {
  ValveRig rig;
  rig.run(2.0, [&] { rig.command(8.0, 8.0, 0.0); });
  vine_lcm::emergency_vent_t vent{};
  vent.utime = rig.now;
  bus::publish(rig.bus, bus::channels::kEmergencyVent, vent);
  const int stops_before = rig.growth_stops;
  rig.run(3 * kPeriodUs * 1e-6);  // a few steps
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kEmergency);
  EXPECT_EQ(rig.drive.spam[0], -1.0);
  EXPECT_EQ(rig.drive.spam[1], -1.0);
  EXPECT_LE(rig.controller.state().setpoint_main_tube_kpa, 5.0);  // below eversion
  EXPECT_EQ(rig.growth_stops, stops_before + 1);                  // growth stopped, once
  rig.run(1.0, [&] { rig.command(8.0, 8.0, 0.0); });  // commands do not override it
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kEmergency);
  EXPECT_LT(rig.plant.pressure_kpa[0], 1.0);
  vent.reset = true;
  bus::publish(rig.bus, bus::channels::kEmergencyVent, vent);
  rig.run(0.1);  // a reset alone does not bring the old set-points back
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kVented);
  EXPECT_EQ(rig.controller.state().setpoint_spam_kpa[0], 0.0);
  rig.run(1.0, [&] { rig.command(2.0, 0.0, 0.0); });
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kOk);
}

TEST(ValveController, MalformedMessagesAreCountedAndIgnored) {
  ValveRig rig;
  std::mt19937 rng(3);
  rig.run(1.0, [&] {
    rig.command(3.0, 0.0, 0.0);
    std::vector<std::uint8_t> junk(1 + rng() % 80);
    for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
    rig.bus.publishRaw(bus::channels::kPressureCommand, junk.data(), junk.size());  // random bytes
    vine_lcm::growth_state_t wrong{};  // a different type on the command channel
    wrong.alpha = 1.0;
    bus::publish(rig.bus, bus::channels::kPressureCommand, wrong);
    vine_lcm::pressure_command_t c{};
    std::vector<std::uint8_t> buf(c.getEncodedSize());
    c.encode(buf.data(), 0, static_cast<int>(buf.size()));
    rig.bus.publishRaw(bus::channels::kPressureCommand, buf.data(), buf.size() - 3);  // truncated
    rig.bus.publishRaw(bus::channels::kSensorPressures, junk.data(), junk.size());
  });
  EXPECT_NEAR(rig.plant.pressure_kpa[0], 3.0, 0.1);
  EXPECT_GE(rig.last_state.commands_dropped, 3 * 29);
  EXPECT_GT(rig.backend.droppedReadings(), 25);
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kOk);
}

TEST(ValveController, StaleSensorsVentTheSpams) {
  ValveRig rig;
  rig.run(2.0, [&] { rig.command(5.0, 0.0, 0.0); });
  rig.sensors_alive = false;
  rig.run(0.5, [&] { rig.command(5.0, 0.0, 0.0); });
  EXPECT_TRUE(rig.controller.state().faults & pressure_state_t::FAULT_SENSOR_STALE);
  EXPECT_EQ(rig.drive.spam[0], -1.0);
  EXPECT_LT(rig.plant.pressure_kpa[0], 2.0);
}

TEST(ValveController, RepeatedSequenceNumbersAreIgnored) {
  ValveRig rig;
  rig.run(0.5, [&] { rig.command(2.0, 0.0, 0.0); });
  const std::int64_t accepted = rig.controller.state().commands_accepted;
  rig.run(1.5, [&] {
    --rig.sequence;  // replays the same sequence number
    rig.command(2.0, 0.0, 0.0);
  });
  EXPECT_EQ(rig.controller.state().commands_accepted, accepted);
  EXPECT_GT(rig.controller.state().duplicate_commands, 40);
  EXPECT_EQ(rig.controller.state().watchdog, WatchdogState::kVented);
}

TEST(ValveController, OptionsAreValidatedByName) {
  ValveControllerOptions o = ValveRig::options();
  o.vent_after_ms = 100.0;
  try {
    o.validate();
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("vent_after_ms"), std::string::npos);
  }
}

TEST(SerialValveBackend, RegulatesAFakeBoardOnAPseudoTerminal) {
  testing::FakeValveBoard board;
  SerialValveBackend backend(board.devicePath(), 115200, 500.0);
  bus::InMemoryBus bus;
  ValveController controller(ValveRig::options(), bus, backend);
  std::int64_t now = 0, sequence = 0;
  backend.requestZero();
  const std::uint8_t bad_crc[] = {0x04, 'P', 0x01, 0x02, 0x00};  // COBS-valid, CRC wrong
  board.pty().write(bad_crc, sizeof bad_crc);
  board.writeRaw(std::string("garbage\0", 8));
  for (int k = 0; k < 1500; ++k) {     // 3 s at 500 Hz
    if (k % 16 == 0) {
      vine_lcm::pressure_command_t c{};
      c.utime = now;
      c.sequence = ++sequence;
      c.spam_pressure_kpa[1] = 4.0;
      c.main_tube_pressure_kpa = 8.0;
      bus::publish(bus, bus::channels::kPressureCommand, c);
    }
    bus.dispatch(0);
    board.step(kPeriodUs * 1e-6, now * 1e-3);
    std::this_thread::sleep_for(std::chrono::microseconds(200));  // the pty delivers asynchronously
    controller.step(now);
    now += kPeriodUs;
  }
  EXPECT_EQ(board.zeroRequests(), 1);
  EXPECT_TRUE(backend.zeroAcknowledged());
  EXPECT_GT(board.valveFrames(), 1400);
  EXPECT_EQ(board.badFrames(), 0);
  EXPECT_GE(backend.droppedReadings(), 2);
  EXPECT_GT(backend.readingsReceived(), 1400);
  EXPECT_FALSE(backend.linkStalled());
  EXPECT_FALSE(backend.boardVented());
  EXPECT_NEAR(board.plant.pressure_kpa[1], 4.0, 0.1);
  EXPECT_NEAR(board.plant.pressure_kpa[3], 8.0, 0.2);
}

}  // namespace
}  // namespace vine::nodes
