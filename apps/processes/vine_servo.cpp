// vine-servo: the eye-in-hand visual servo (start-up Jacobian calibration, Eqs. 43-51) on
// the tracker's LCM features, or with its own camera and tracker in-process; pause, manual
// steering (keyboard or VINE_MANUAL) and an optional display.
#include <memory>

#include "vine/app/process_main.hpp"
#include "tracking_cli.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/nodes/eye_in_hand.hpp"
#include "vine/visp/camera.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"vine-servo: the visual servo of Sec. IV on VINE_FEATURE (or its own camera and tracker), VINE_IMU, "
               "VINE_PRESSURE_STATE"};
  std::string robot_path = "config/robot.yaml", servo_path = "config/servo.yaml";
  std::string camera_path = "config/cameras/tip_fisheye_170.yaml", lcm_url, record_path;
  double rate_hz = 100.0;
  vine::app::TrackingCli tracking;
  tracking.source = "features";
  cli.add_option("--robot", robot_path, "The controller's robot model")->capture_default_str();
  cli.add_option("--config", servo_path, "Servo YAML")->capture_default_str();
  cli.add_option("--camera", camera_path, "Camera YAML")->capture_default_str();
  vine::app::addTrackingOptions(cli, tracking,
                                "features (VINE_FEATURE from vine-tracker), or its own camera: lcm, v4l2:DEVICE, "
                                "video:FILE, images:PATTERN");
  cli.add_option("--rate", rate_hz, "Periodic step rate [Hz] (a feature steps the servo at once; periodic steps keep the command stream alive)")->capture_default_str();
  cli.add_option("--record-commands", record_path, "Write the commands sent to this CSV at exit");
  std::string calibration_path;
  bool recalibrate = false;
  cli.add_option("--calibration-file", calibration_path,
                 "Persist the start-up calibration here (YAML, written when one finishes) and, at start, resume "
                 "with the one already there (a restarted servo does not recalibrate)");
  cli.add_flag("--recalibrate", recalibrate, "--calibration-file: ignore the file there and calibrate (then overwrite it)");
  int realtime_priority = 0;
  vine::app::addRealtimePriorityOption(cli, realtime_priority);
  cli.add_option("--lcm-url", lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  std::string key_file;
  cli.add_option("--key-file", key_file, vine::app::kKeyFileHelp);
  return vine::app::runProcessMain("vine-servo", cli, argc, argv, lcm_url, [&] {
    const vine::RobotParameters robot = vine::io::loadRobotYaml(robot_path);
    vine::nodes::ServoNodeOptions options;
    options.servo = vine::io::loadServoYaml(servo_path, robot);
    options.calibration_path = calibration_path;
    options.recalibrate = recalibrate;
    std::cout << vine::io::servoYamlText(options.servo);
    const vine::KannalaBrandtCamera c = vine::visp::loadCameraYaml(camera_path);
    vine::app::ProcessBus process_bus(lcm_url, vine::app::resolveKeyFile(key_file, ""));
    std::cout << "bus: " << process_bus.describe() << std::endl;
    vine::bus::MessageBus& bus = process_bus.bus();
    const bool own_tracker = tracking.source != "features";
    if (tracking.display && !own_tracker) {
      throw vine::InvalidInput("--display: needs the servo's own camera (--source lcm, v4l2:, video: or images:)");
    }
    std::unique_ptr<vine::nodes::TrackerNode> tracker;
    if (own_tracker) tracker = vine::app::makeTrackerNode(tracking, vine::visp::toVispCamera(c), c.width, c.height, bus);
    options.subscribe_features = !own_tracker;
    vine::nodes::ServoNode node(options, robot, c, bus);
    if (node.resumedCalibration()) std::cout << "calibration: resumed from " << calibration_path << std::endl;
    if (own_tracker) {  // the command line chose the target: it is the first waypoint
      vine::servo::Waypoint w;
      w.target_id = tracking.target_id;
      w.kind = vine::servo::DesignationKind::kObject;
      node.controller().addWaypoint(w);
      std::cout << "source: " << tracker->source().describe() << ", tracker: " << tracking.tracker << std::endl;
    }
    std::unique_ptr<vine::visp::CameraDisplay> display;
    if (tracking.display) display = std::make_unique<vine::visp::CameraDisplay>("vine-servo");
    vine::nodes::ServoCommandRecord record;
    vine::app::LoopOptions loop;
    loop.rate_hz = rate_hz;
    loop.realtime_priority = realtime_priority;
    loop.input_ready = [&] { return own_tracker ? tracker->framePending() : node.featurePending(); };
    loop.health = {"vine-servo", nullptr,
                   [&] { return std::string(vine::servo::servoStateName(node.controller().state())); }};
    vine::app::runLoop(bus, loop, [&](std::int64_t now) {
      const bool new_frame = own_tracker ? vine::nodes::stepWithOwnTracker(*tracker, node, now) : (node.step(now), false);
      if (!record_path.empty()) record.add(node.output());
      if (display && new_frame) {
        display->show(tracker->lastImage(), vine::nodes::servoOverlay(node, &tracker->lastFeature()));
        if (const std::optional<Eigen::Vector2d> click = display->click()) {
          tracker->designate(vine::visp::Designation{*click, tracking.box_px}, tracking.target_id);
        }
        if (!vine::nodes::applyOperatorKey(display->key(), node, now)) vine::app::requestStop();
      }
      if (own_tracker && tracker->source().finished()) vine::app::requestStop();
    });
    if (!record_path.empty()) vine::io::writeTextFileAtomically(record_path, record.csvText());
    std::cout << "vine-servo: state " << vine::servo::servoStateName(node.controller().state()) << ", "
              << node.output().command.sequence << " commands" << (own_tracker ? ", " + std::to_string(tracker->published()) + " features" : "")
              << (display && display->opened() ? ", display opened" : "") << std::endl;
  });
}
