#pragma once
// The servo process's node: the newest message of each input channel into
// servo::ServoController::step(now), its command out on VINE_PRESSURE_CMD (with the main-tube
// set-point that keeps the robot pressurised; growth itself is the operator's), its status on
// VINE_SERVO_STATUS every step (with the step's inputs, for replay; just before it, every spin
// estimator's beta on VINE_SPIN_ESTIMATES), and the start-up
// calibration's result on VINE_JACOBIAN_CALIBRATION (every attempt's: the Jacobian, or the
// refusal's sentence, also in the status while refused). With calibration.hold_growth it holds
// growth (VINE_GROWTH_CMD, KIND_HOLD) from the first stroke of every attempt and releases it
// when one is accepted; a refusal keeps it. Waypoints arrive on VINE_WAYPOINTS or one
// at a time on VINE_DESIGNATION (a designation repeating the last one's sequence is the
// publisher's latched repeat, not a new waypoint). Manual steering (manual_command_t) arrives on VINE_MANUAL or
// from manual() (a keyboard). Features come from VINE_FEATURE, or (subscribe_features false:
// the servo runs its own tracker) only through feedFeature(). Operator commands (pause, resume, next, recalibrate) on
// VINE_OPERATOR.
// A designation of another target than the current one also switches to the next waypoint at
// once (the operator's "go there now"). With servo.stop_growth_on_loss, entering TargetLost
// also publishes a growth stop on VINE_GROWTH_CMD (the operator resumes growth). Otherwise a
// search after a loss (status.searching) holds growth (KIND_HOLD) while it lasts and
// releases it (KIND_RELEASE) once the target is back: the latched rate (the operator's or
// the scenario's) applies again, and an operator's growth command during the search stands.
// Recovery (a restarted servo): with calibration_path set, every new start-up calibration is
// written there (atomically), and at construction a file already there is loaded, checked
// (io::loadCalibratedJacobian: names file, line and key; vine::InvalidInput) and used, so the
// servo resumes servoing without the strokes; recalibrate ignores the file (and overwrites it
// once the new calibration is done).
#include <optional>
#include <string>

#include "vine/bus/typed_channel.hpp"
#include "vine/servo/servo_controller.hpp"

namespace vine::nodes {

struct ServoNodeOptions {
  servo::ServoOptions servo;
  double main_tube_kpa = 10.0;  // within the robot's main-tube band
  bool subscribe_features = true;
  std::string calibration_path = "";  // empty: not persisted
  bool recalibrate = false;      // ignore a persisted calibration
  void validate(const RobotParameters& robot) const;
};

class ServoNode {
 public:
  ServoNode(const ServoNodeOptions& options, const RobotParameters& robot,
            const KannalaBrandtCamera& camera, bus::MessageBus& bus);
  void step(std::int64_t now_us);
  /// Operator commands from the scenario driver or a keyboard (hold, resume, next, recalibrate).
  void command(servo::OperatorCommand c) { pending_command_ = c; }
  /// Manual steering from the keyboard (as a manual_command_t on VINE_MANUAL would).
  void manual(bool enable, const Eigen::Vector2d& heading_rate_per_s, std::int64_t now_us);
  /// A feature from an in-process tracker (as one on VINE_FEATURE would).
  void feedFeature(const vine_lcm::image_feature_t& f);
  const servo::ServoInputs& inputs() const { return inputs_; }
  servo::ServoController& controller() { return controller_; }
  const servo::ServoController& controller() const { return controller_; }
  const servo::ServoOutput& output() const { return controller_.output(); }
  std::int64_t inputsDropped() const;
  /// A feature arrived since the last step (the process steps at once: event-driven).
  bool featurePending() const { return feature_pending_; }
  /// The calibration came from calibration_path (not from strokes in this process).
  bool resumedCalibration() const { return resumed_calibration_; }

 private:
  void publishOutputs(std::int64_t now_us);
  void loadPersistedCalibration();
  void persistCalibration();
  void publishCalibration(std::int64_t now_us);
  void publishSpinEstimates(std::int64_t now_us, const servo::ServoStatus& status);
  void publishGrowth(std::int64_t now_us, std::int8_t kind, double rate_per_s);
  void holdGrowthWhileCalibrating(std::int64_t now_us);
  void stopGrowthOnLoss(std::int64_t now_us);
  void repeatGrowthWord(std::int64_t now_us);
  void addWaypoint(const vine_lcm::designation_t& d);

  ServoNodeOptions options_;
  servo::ServoController controller_;
  bus::MessageBus& bus_;
  servo::ServoInputs inputs_;
  servo::OperatorCommand pending_command_ = servo::OperatorCommand::kNone;
  std::int64_t last_published_command_ = 0;
  std::int64_t manual_inputs_ = 0;
  std::int64_t last_designation_sequence_ = -1;
  int calibration_published_for_attempt_ = -1;  // the attempt whose outcome was published
  int growth_held_for_attempt_ = 0;            // the attempt that published a growth hold
  bool growth_held_ = false;
  std::int32_t designations_received_ = 0;    // counts for the status (replay feeds as many)
  std::int32_t waypoint_lists_received_ = 0;
  bool feature_pending_ = false;
  bool target_was_lost_ = false;
  std::int64_t growth_stop_sequence_ = 0;
  std::optional<vine_lcm::growth_command_t> growth_word_;  // the latest hold or release (repeated)
  std::int64_t growth_word_sent_us_ = 0;
  bool resumed_calibration_ = false;
  std::optional<std::int64_t> persisted_utime_;  // of the calibration on disk
  bool search_holds_growth_ = false;
  std::optional<bus::Subscription<vine_lcm::image_feature_t>> features_;
  bus::Subscription<vine_lcm::imu_t> imu_;
  bus::Subscription<vine_lcm::pressure_state_t> pressure_;
  bus::Subscription<vine_lcm::growth_state_t> growth_;
  bus::Subscription<vine_lcm::waypoint_list_t> waypoints_;
  bus::Subscription<vine_lcm::designation_t> designation_;
  bus::Subscription<vine_lcm::manual_command_t> manual_;
  bus::Subscription<vine_lcm::operator_command_t> operator_;
};

/// The commands a servo sent, one CSV row per new command sequence (`vine-servo
/// --record-commands`): utime_us, sequence, answered_frame_utime_us, state, p1..p3_kpa,
/// angular_error_deg.
class ServoCommandRecord {
 public:
  void add(const servo::ServoOutput& out);  // a repeated sequence adds nothing
  std::string csvText() const;

 private:
  std::int64_t last_sequence_ = 0;
  std::string rows_;
};

}  // namespace vine::nodes
