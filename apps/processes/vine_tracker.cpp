// vine-tracker: vpDot2 on the tip camera's frames (VINE_CAMERA) -> VINE_FEATURE.
#include "process_main.hpp"
#include "vine/io/camera_yaml.hpp"
#include "vine/nodes/tracker_node.hpp"
#include "vine/visp/camera.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"vine-tracker: the target light in the tip camera (vpDot2), features on VINE_FEATURE"};
  std::string camera_path = "config/cameras/tip_fisheye_170.yaml", lcm_url;
  vine::nodes::TrackerNodeOptions options;
  cli.add_option("--camera", camera_path, "Camera YAML (Kannala-Brandt intrinsics)")->capture_default_str();
  cli.add_option("--min-grey", options.blob.min_grey_level, "Acquisition threshold (0-255)")->capture_default_str();
  int realtime_priority = 0;
  cli.add_option("--realtime-priority", realtime_priority, "SCHED_FIFO priority 1..99 (0: normal scheduling)")
      ->capture_default_str()->check(CLI::Range(0, 99));
  cli.add_option("--lcm-url", lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  return vine::app::runProcessMain("vine-tracker", cli, argc, argv, lcm_url, [&] {
    const vine::sim::CameraIntrinsics c = vine::io::loadCameraYaml(camera_path);
    const vine::servo::KannalaBrandtIntrinsics k = vine::io::servoIntrinsics(c);
    std::cout << "camera: " << camera_path << " px " << k.px << " u0 " << k.u0 << " v0 " << k.v0 << std::endl;
    vine::bus::LcmBus bus(vine::bus::resolveLcmUrl(lcm_url));
    vine::nodes::TrackerNode node(options, vine::visp::toVispCamera(k), bus);
    // On frame arrival (event-driven); the periodic step only keeps the health ticking.
    vine::app::LoopOptions loop;
    loop.rate_hz = 50.0;
    loop.realtime_priority = realtime_priority;
    loop.input_ready = [&] { return node.framePending(); };
    loop.health = {"vine-tracker", [&] { return node.cameraCounters().dropped(); },
                   [&] { return std::string(node.published() == 0 ? "waiting" : node.tracker().tracking() ? "tracking" : "lost"); }};
    vine::app::runLoop(bus, loop, [&](std::int64_t now) { node.step(now); });
  });
}
