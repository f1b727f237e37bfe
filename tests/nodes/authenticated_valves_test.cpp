// The valve controller on an authenticated bus (bus/authentication.hpp, docs/security.md): the
// servo's signed commands and the plant's signed sensor readings (the wires, in simulation)
// are obeyed; foreign, stale, replayed and wrongly keyed commands are refused, counted in
// the state's commands_dropped, and never feed the watchdog, so a stream of only those (even
// two captured commands alternated, which kept today's watchdog satisfied) lets it vent.
// Three AuthenticatedBus instances on one in-memory wire stand for three processes.
#include <gtest/gtest.h>

#include <functional>

#include "node_rigs.hpp"
#include "support/fake_pneumatics.hpp"
#include "vine/bus/authentication.hpp"
#include "vine/nodes/sim_valve_backend.hpp"
#include "vine/nodes/valve_controller.hpp"

namespace vine::nodes {
namespace {

using testing::Bytes;
using vine_lcm::pressure_state_t;
constexpr std::int64_t kPeriodUs = testing::kValvePeriodUs;

bus::BusKey keyOf(std::uint8_t fill) {
  std::array<std::uint8_t, bus::BusKey::kBytes> bytes{};
  bytes.fill(fill);
  return bus::BusKey::fromBytes(bytes);
}

vine_lcm::pressure_command_t commandOf(std::int64_t utime, std::int64_t sequence, double p1_kpa) {
  vine_lcm::pressure_command_t c{};
  c.utime = utime;
  c.sequence = sequence;
  c.spam_pressure_kpa[0] = p1_kpa;
  c.main_tube_pressure_kpa = 10.0;
  return c;
}

struct KeyedValves {
  bus::InMemoryBus wire;
  std::int64_t now = 1'700'000'000'000'000;
  bus::AuthenticatedBus valves_bus{wire, keyOf(7), [this] { return now; }};
  bus::AuthenticatedBus plant_bus{wire, keyOf(7), [this] { return now; }};
  bus::AuthenticatedBus servo_bus{wire, keyOf(7), [this] { return now; }};
  SimValveBackend backend{valves_bus};
  ValveController controller{testing::ValveRig::options(), valves_bus, backend};
  testing::FakePneumatics plant;
  ValveDrive drive;
  std::vector<Bytes> captured_commands;  // the servo's, as an attacker on the wire sees them
  std::int64_t sequence = 0;
  bus::Subscription<vine_lcm::valve_output_t> outputs{plant_bus, bus::channels::kValveOutput,
                                                      [this](const vine_lcm::valve_output_t& m) {
                                                        drive = ValveDrive{{m.spam_valve[0], m.spam_valve[1], m.spam_valve[2]},
                                                                           m.main_tube_valve};
                                                      }};
  KeyedValves() {
    wire.subscribeAll([this](const std::string& channel, const std::uint8_t* d, std::size_t n) {
      if (channel == bus::channels::kPressureCommand) captured_commands.emplace_back(d, d + n);
    });
  }
  void servoCommand(double p1_kpa) { bus::publish(servo_bus, bus::channels::kPressureCommand, commandOf(now, ++sequence, p1_kpa)); }
  void inject(const Bytes& bytes) { wire.publishRaw(bus::channels::kPressureCommand, bytes.data(), bytes.size()); }
  /// `seconds` at 500 Hz with signed sensor readings; every_33ms(k) with k = 0, 1, 2 ...
  void run(double seconds, const std::function<void(int)>& every_33ms = {}) {
    const std::int64_t end = now + static_cast<std::int64_t>(seconds * 1e6);
    int k = 0;
    for (std::int64_t next = now; now < end; now += kPeriodUs) {
      if (every_33ms && now >= next) {
        every_33ms(k++);
        next += 33'333;
      }
      vine_lcm::sensor_pressures_t s{};
      s.utime = now;
      for (int i = 0; i < 3; ++i) s.spam_pressure_kpa[i] = plant.pressure_kpa[i];
      s.main_tube_pressure_kpa = plant.pressure_kpa[3];
      bus::publish(plant_bus, bus::channels::kSensorPressures, s);
      wire.dispatch(0);
      controller.step(now);
      wire.dispatch(0);
      plant.step(drive, kPeriodUs * 1e-6);
    }
  }
  /// Commanded at 4 kPa for a second: OK, tracking.
  void commanded() {
    run(1.0, [this](int) { servoCommand(4.0); });
    ASSERT_EQ(controller.state().watchdog, WatchdogState::kOk);
    ASSERT_EQ(controller.state().setpoint_spam_kpa[0], 4.0);
  }
  /// For 1.2 s only `attack(k)` at 30 Hz: refused, counted, and the watchdog vents.
  void expectRefusedAndVented(const std::function<void(int)>& attack) {
    const std::int64_t dropped_before = controller.state().commands_dropped;
    const std::int64_t accepted_before = controller.state().commands_accepted;
    int sent = 0;
    run(1.2, [&](int k) {
      attack(k);
      ++sent;
    });
    EXPECT_EQ(controller.state().watchdog, WatchdogState::kVented);
    EXPECT_EQ(controller.state().commands_accepted, accepted_before) << "nothing refused was accepted";
    EXPECT_EQ(controller.state().setpoint_spam_kpa[0], 0.0);
    run(0.02);  // one more state message
    EXPECT_EQ(controller.state().commands_dropped - dropped_before, sent) << "every refused command counted";
  }
};

TEST(AuthenticatedValves, ObeySignedCommandsAndSignedSensorReadings) {
  KeyedValves v;
  v.commanded();
  v.run(1.0, [&](int) { v.servoCommand(4.0); });
  EXPECT_NEAR(v.plant.pressure_kpa[0], 4.0, 0.1);
  EXPECT_EQ(v.controller.state().faults & pressure_state_t::FAULT_SENSOR_STALE, 0);
  EXPECT_EQ(v.controller.state().commands_dropped, 0);
  EXPECT_EQ(v.valves_bus.droppedMessages(), 0);
}

TEST(AuthenticatedValves, RefuseAndCountForeignUnsignedCommands) {
  KeyedValves v;
  v.commanded();
  v.expectRefusedAndVented([&](int k) { v.inject(testing::encoded(commandOf(v.now, 5000 + k, 9.0))); });
  EXPECT_GT(v.valves_bus.rejections(bus::channels::kPressureCommand).unauthenticated, 30);
}

TEST(AuthenticatedValves, RefuseAndCountStaleCommands) {
  KeyedValves v;
  v.commanded();
  std::int64_t old_clock = 0;
  bus::AuthenticatedBus late_servo(v.wire, keyOf(7), [&] { return old_clock; });
  v.expectRefusedAndVented([&](int k) {
    old_clock = v.now - 10'000'000;  // a command signed 10 s ago
    bus::publish(late_servo, bus::channels::kPressureCommand, commandOf(old_clock, 7000 + k, 9.0));
  });
  EXPECT_GT(v.valves_bus.rejections(bus::channels::kPressureCommand).stale, 30);
}

TEST(AuthenticatedValves, RefuseAndCountReplayedCommands) {
  KeyedValves v;
  v.commanded();
  const std::vector<Bytes> captured = v.captured_commands;
  ASSERT_EQ(captured.size(), 30u);  // a second at 30 Hz
  // The last ten, resent in turn: replayed while inside the freshness window, then stale too.
  v.expectRefusedAndVented([&](int k) { v.inject(captured[captured.size() - 1 - static_cast<std::size_t>(k % 10)]); });
  const bus::RejectionCounters r = v.valves_bus.rejections(bus::channels::kPressureCommand);
  EXPECT_GT(r.replayed, 8);
  EXPECT_EQ(r.replayed + r.stale, r.total());
}

TEST(AuthenticatedValves, RefuseAndCountWronglyKeyedCommands) {
  KeyedValves v;
  v.commanded();
  bus::AuthenticatedBus intruder(v.wire, keyOf(8), [&] { return v.now; });
  v.expectRefusedAndVented(
      [&](int k) { bus::publish(intruder, bus::channels::kPressureCommand, commandOf(v.now, 6000 + k, 9.0)); });
  EXPECT_GT(v.valves_bus.rejections(bus::channels::kPressureCommand).wrong_key, 30);
}

TEST(AuthenticatedValves, TwoReplayedCommandsAlternatedLetTheWatchdogVent) {
  KeyedValves v;
  v.commanded();
  const Bytes a = v.captured_commands[v.captured_commands.size() - 2];
  const Bytes b = v.captured_commands.back();
  v.expectRefusedAndVented([&](int k) { v.inject(k % 2 == 0 ? a : b); });
  v.run(1.0, [&](int) { v.servoCommand(3.0); });  // the servo back: the stream resumes
  EXPECT_EQ(v.controller.state().watchdog, WatchdogState::kOk);
  EXPECT_EQ(v.controller.state().setpoint_spam_kpa[0], 3.0);
}

TEST(AuthenticatedValves, SpoofedSensorReadingsAreRefused) {
  KeyedValves v;
  v.commanded();
  // Only "0 kPa" readings from a foreign process: refused, so the controller is blind (stale
  // sensor: sPAMs vented), never filling toward the set-point on a lie.
  const std::int64_t end = v.now + 200'000;
  for (; v.now < end; v.now += kPeriodUs) {
    vine_lcm::sensor_pressures_t lie{};
    lie.utime = v.now;
    const Bytes bytes = testing::encoded(lie);
    v.wire.publishRaw(bus::channels::kSensorPressures, bytes.data(), bytes.size());
    if (v.now % 33'000 < kPeriodUs) v.servoCommand(4.0);
    v.wire.dispatch(0);
    v.controller.step(v.now);
    v.wire.dispatch(0);
    v.plant.step(v.drive, kPeriodUs * 1e-6);
  }
  EXPECT_TRUE(v.controller.state().faults & pressure_state_t::FAULT_SENSOR_STALE);
  EXPECT_LE(v.drive.spam[0], 0.0) << "no filling on spoofed readings";
  EXPECT_GT(v.valves_bus.rejections(bus::channels::kSensorPressures).unauthenticated, 90);
  EXPECT_GT(v.backend.droppedReadings(), 90);
}

TEST(AuthenticatedValves, MalformedEmergencyVentsAreCountedWithEveryOtherDrop) {
  KeyedValves v;
  v.commanded();
  const Bytes garbage = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  for (int k = 0; k < 4; ++k) v.servo_bus.publishRaw(bus::channels::kEmergencyVent, garbage.data(), garbage.size());
  v.wire.publishRaw(bus::channels::kEmergencyVent, garbage.data(), garbage.size());  // unsigned too
  v.wire.dispatch(0);
  EXPECT_EQ(v.valves_bus.droppedMessages(), 5) << "4 malformed + 1 unauthenticated: what VINE_HEALTH reports";
  EXPECT_EQ(v.controller.inputsDropped(), 5);
}

}  // namespace
}  // namespace vine::nodes
