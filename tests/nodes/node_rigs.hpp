#pragma once
// Node test rigs: a bus that records what is published on it and which channels the node
// subscribed to, the valve controller against a fake pneumatic plant, and the servo node
// against a simulated vine (libvine's kinematics, tests/servo/servo_plant.hpp), each stepped
// in lockstep on an in-memory bus.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "servo_plant.hpp"
#include "vine/bus/growth_words.hpp"
#include "support/fake_pneumatics.hpp"
#include "vine/bus/message_bus.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/nodes/servo_node.hpp"
#include "vine/nodes/sim_valve_backend.hpp"
#include "vine/nodes/valve_controller.hpp"

namespace vine::testing {

using Bytes = std::vector<std::uint8_t>;

template <typename T>
Bytes encoded(const T& message) {
  Bytes bytes(static_cast<std::size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

/// An InMemoryBus that records every published message and the channels subscribed before
/// freezeSubscriptions() (a rig freezes them once its node is built, so that the test's own
/// subscriptions are not counted as the node's).
class RecordingBus final : public bus::MessageBus {
 public:
  void publishRaw(const std::string& channel, const void* data, std::size_t size) override;
  void subscribeRaw(const std::string& channel, bus::RawHandler handler) override;
  int dispatch(int timeout_ms) override { return inner_.dispatch(timeout_ms); }

  /// Delivers bytes without recording them (what a test injects).
  void inject(const std::string& channel, const Bytes& bytes);
  void freezeSubscriptions() { frozen_ = true; }
  const std::set<std::string>& nodeSubscriptions() const { return node_subscriptions_; }
  const std::vector<std::pair<std::string, Bytes>>& published() const { return published_; }

 private:
  bus::InMemoryBus inner_;
  bool frozen_ = false;
  std::set<std::string> node_subscriptions_;
  std::vector<std::pair<std::string, Bytes>> published_;
};

inline constexpr std::int64_t kValvePeriodUs = 2000;  // 500 Hz

/// ValveController + SimValveBackend, with a fake plant answering on the sensor channel.
class ValveRig {
 public:
  explicit ValveRig(const nodes::ValveControllerOptions& options = ValveRig::options());
  static nodes::ValveControllerOptions options();

  /// Publishes a command with the next sequence number.
  void command(double p1, double p2, double p3, double main_tube = 10.0);
  void emergencyVent(bool reset);
  /// Runs for `seconds` at 500 Hz: `every_33ms` (if any) publishes commands; `every_tick`
  /// runs after the sensor reading is published, before the bus is dispatched.
  void run(double seconds, const std::function<void()>& every_33ms = {},
           const std::function<void()>& every_tick = {});

  RecordingBus bus;
  nodes::SimValveBackend backend;
  nodes::ValveController controller;
  FakePneumatics plant;
  nodes::ValveDrive drive;
  std::unique_ptr<bus::Subscription<vine_lcm::pressure_state_t>> states;
  std::unique_ptr<bus::Subscription<vine_lcm::growth_command_t>> growth;
  vine_lcm::pressure_state_t last_state{};
  int state_count = 0, growth_stops = 0;
  std::int64_t now = 1'000'000, sequence = 0;
  bool sensors_alive = true;
  double max_spam_kpa = 0.0;       // in the plant
  double max_setpoint_kpa = 0.0;   // in any published pressure state
};

/// ServoNode against a SimulatedVine at the camera rate: each frame publishes the tracker's
/// feature of the servo's current target (valid unless `target_lost`), the IMU, the pressure
/// state and the growth state, steps the node, and holds the commanded set-point on the
/// plant for one frame. Growth commands on VINE_GROWTH_CMD set the plant's growth rate (a
/// rate latches and lifts a hold; a hold stops growth until released).
class ServoRig {
 public:
  static constexpr std::int64_t kFrameUs = 33333;
  explicit ServoRig(const nodes::ServoNodeOptions& options = defaultOptions(),
                    const servo::testing::PlantOptions& plant_options = {});
  static nodes::ServoNodeOptions defaultOptions();

  /// Designates a far target (base-frame direction) on VINE_DESIGNATION.
  void designate(int target_id, const Eigen::Vector3d& d_Base);
  /// One camera frame; `between` runs after the inputs are published, before dispatch.
  void frame(const std::function<void()>& between = {});
  void frames(int count) {
    for (int k = 0; k < count; ++k) frame();
  }
  /// Frames until the start-up calibration ends (or max_frames); false if it did not.
  bool calibrate(int max_frames = 1500);
  void growthCommand(double rate_per_s);
  double currentErrorDeg() const;

  RecordingBus bus;
  servo::testing::SimulatedVine plant;
  nodes::ServoNode node;
  bool target_lost = false;
  bool growth_held = false;          // a KIND_HOLD not yet released or overridden
  double operator_rate_per_s = 0.0;  // the latched KIND_RATE
  std::int64_t now_us = 1'000'000;
  std::int64_t sequence = 0, growth_sequence = 0;
  std::map<int, Eigen::Vector3d> targets;
  std::vector<vine_lcm::pressure_command_t> commands;
  std::vector<vine_lcm::growth_command_t> growth_commands;  // applied (repeats of a word once)
  int growth_datagrams = 0;                                 // received, repeats included
  bus::GrowthWordFilter growth_words;
  std::vector<vine_lcm::servo_status_t> statuses;
  std::unique_ptr<bus::Subscription<vine_lcm::pressure_command_t>> command_sub;
  std::unique_ptr<bus::Subscription<vine_lcm::growth_command_t>> growth_sub;
  std::unique_ptr<bus::Subscription<vine_lcm::servo_status_t>> status_sub;
};

}  // namespace vine::testing
