#pragma once
// The servo process's node: the newest message of each input channel into
// servo::ServoController::step(now), its command out on VINE_PRESSURE_CMD (with the main-tube
// set-point that keeps the robot pressurised; growth itself is the operator's), its status on
// VINE_SERVO_STATUS every step (with the step's inputs, for replay), and the start-up
// calibration's result on VINE_JACOBIAN_CALIBRATION. Waypoints arrive on VINE_WAYPOINTS or one
// at a time on VINE_DESIGNATION.
#include <optional>

#include "vine/bus/typed_channel.hpp"
#include "vine/servo/servo_controller.hpp"

namespace vine::nodes {

struct ServoNodeOptions {
  servo::ServoOptions servo;
  double main_tube_kpa = 10.0;  // within the robot's main-tube band
  void validate(const RobotParameters& robot) const;
};

class ServoNode {
 public:
  ServoNode(const ServoNodeOptions& options, const RobotParameters& robot,
            const servo::KannalaBrandtIntrinsics& camera, bus::MessageBus& bus);
  void step(std::int64_t now_us);
  /// Operator commands from the scenario driver or a keyboard (hold, resume, next, recalibrate).
  void command(servo::OperatorCommand c) { pending_command_ = c; }
  servo::ServoController& controller() { return controller_; }
  const servo::ServoOutput& output() const { return controller_.output(); }
  std::int64_t inputsDropped() const;

 private:
  void publishOutputs(std::int64_t now_us);
  void addWaypoint(const vine_lcm::designation_t& d);

  ServoNodeOptions options_;
  servo::ServoController controller_;
  bus::MessageBus& bus_;
  servo::ServoInputs inputs_;
  servo::OperatorCommand pending_command_ = servo::OperatorCommand::kNone;
  std::int64_t last_published_command_ = 0;
  bool calibration_published_ = false;
  std::int32_t designations_received_ = 0;    // counts for the status (replay feeds as many)
  std::int32_t waypoint_lists_received_ = 0;
  bus::Subscription<vine_lcm::image_feature_t> features_;
  bus::Subscription<vine_lcm::imu_t> imu_;
  bus::Subscription<vine_lcm::pressure_state_t> pressure_;
  bus::Subscription<vine_lcm::growth_state_t> growth_;
  bus::Subscription<vine_lcm::waypoint_list_t> waypoints_;
  bus::Subscription<vine_lcm::designation_t> designation_;
};

}  // namespace vine::nodes
