// vine-servo: the visual servo (start-up Jacobian calibration, Eqs. 43-51) on LCM features.
#include "process_main.hpp"
#include "vine/io/camera_yaml.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/nodes/servo_node.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"vine-servo: the visual servo of Sec. IV on VINE_FEATURE, VINE_IMU, VINE_PRESSURE_STATE"};
  std::string robot_path = "config/robot.yaml", servo_path = "config/servo.yaml";
  std::string camera_path = "config/cameras/tip_fisheye_170.yaml", lcm_url;
  double rate_hz = 100.0;  // periodic steps: holding states, watchdog feed
  cli.add_option("--robot", robot_path, "The controller's robot model")->capture_default_str();
  cli.add_option("--config", servo_path, "Servo YAML")->capture_default_str();
  cli.add_option("--camera", camera_path, "Camera YAML")->capture_default_str();
  cli.add_option("--rate", rate_hz, "Periodic step rate [Hz] (a feature steps the servo at once; periodic steps keep the command stream alive)")->capture_default_str();
  int realtime_priority = 0;
  cli.add_option("--realtime-priority", realtime_priority, "SCHED_FIFO priority 1..99 (0: normal scheduling)")
      ->capture_default_str()->check(CLI::Range(0, 99));
  cli.add_option("--lcm-url", lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  return vine::app::runProcessMain("vine-servo", cli, argc, argv, lcm_url, [&] {
    const vine::RobotParameters robot = vine::io::loadRobotYaml(robot_path);
    vine::nodes::ServoNodeOptions options;
    options.servo = vine::io::loadServoYaml(servo_path, robot);
    std::cout << vine::io::servoYamlText(options.servo);
    const vine::sim::CameraIntrinsics c = vine::io::loadCameraYaml(camera_path);
    const vine::servo::KannalaBrandtIntrinsics k = vine::io::servoIntrinsics(c);
    vine::bus::LcmBus bus(vine::bus::resolveLcmUrl(lcm_url));
    vine::nodes::ServoNode node(options, robot, k, bus);
    vine::app::LoopOptions loop;
    loop.rate_hz = rate_hz;
    loop.realtime_priority = realtime_priority;
    loop.input_ready = [&] { return node.featurePending(); };
    loop.health = {"vine-servo", [&] { return node.inputsDropped(); },
                   [&] { return std::string(vine::servo::servoStateName(node.controller().state())); }};
    vine::app::runLoop(bus, loop, [&](std::int64_t now) { node.step(now); });
  });
}
