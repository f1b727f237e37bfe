// vine-tracker: a ViSP tracker (vpDot2, KLT or SSD template) on the tip camera's frames
// (VINE_CAMERA, a V4L2 camera, a video file or an image sequence) -> VINE_FEATURE.
#include <cstdio>

#include "vine/app/process_main.hpp"
#include "tracking_cli.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/visp/camera_display.hpp"
#include "vine/nodes/serial_feature_node.hpp"
#include "vine/visp/camera.hpp"

namespace {

vine::visp::DisplayOverlay trackerOverlay(const vine::nodes::TrackerNode& node) {
  const vine_lcm::image_feature_t& f = node.lastFeature();
  vine::visp::DisplayOverlay overlay;
  if (f.valid) overlay.feature_uv_px = Eigen::Vector2d(f.pixel_uv[0], f.pixel_uv[1]);
  overlay.feature_valid = f.valid;
  char line[96];
  std::snprintf(line, sizeof line, "%s: %s, quality %.2f, target %d", vine::visp::trackerKindName(node.tracker().kind()),
                f.valid ? "tracking" : "lost", f.quality, f.target_id);
  overlay.lines.emplace_back(line);
  overlay.lines.emplace_back("click: designate, q: quit");
  return overlay;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"vine-tracker: the target in the tip camera (vpDot2, KLT or template), features on VINE_FEATURE"};
  std::string camera_path = "config/cameras/tip_fisheye_170.yaml", lcm_url;
  vine::app::TrackingCli tracking;
  double rate_hz = 200.0;
  cli.add_option("--camera", camera_path, "Camera YAML (Kannala-Brandt intrinsics)")->capture_default_str();
  vine::app::addTrackingOptions(cli, tracking, "lcm, v4l2:DEVICE, video:FILE, images:PATTERN (printf, e.g. f_%04d.png) or serial:DEVICE "
                                             "(tracker hardware reporting the target, docs/tracker_and_servo.md)");
  cli.add_option("--rate", rate_hz, "Poll rate [Hz] for file and camera sources (LCM frames are tracked on arrival)")->capture_default_str();
  int realtime_priority = 0;
  vine::app::addRealtimePriorityOption(cli, realtime_priority);
  cli.add_option("--lcm-url", lcm_url, "LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)");
  std::string key_file;
  cli.add_option("--key-file", key_file, vine::app::kKeyFileHelp);
  int serial_baud = 115200;
  double serial_latency_ms = 0.0;
  cli.add_option("--serial-baud", serial_baud, "serial: the tracker device's baud rate")->capture_default_str();
  cli.add_option("--serial-latency-ms", serial_latency_ms, "serial: the device's delay from exposure to report (frame_utime)")
      ->capture_default_str()->check(CLI::Range(0.0, 1000.0));
  return vine::app::runProcessMain("vine-tracker", cli, argc, argv, lcm_url, [&] {
    const vine::KannalaBrandtCamera c = vine::visp::loadCameraYaml(camera_path);
    vine::app::ProcessBus process_bus(lcm_url, vine::app::resolveKeyFile(key_file, ""));
    std::cout << "bus: " << process_bus.describe() << std::endl;
    vine::bus::MessageBus& bus = process_bus.bus();
    if (tracking.source.rfind("serial:", 0) == 0) {  // the target from tracker hardware on a serial line
      vine::nodes::SerialFeatureOptions o;
      o.device = tracking.source.substr(7);
      o.baud = serial_baud;
      o.image_width = c.width;
      o.image_height = c.height;
      o.target_id = tracking.target_id;
      o.latency_ms = serial_latency_ms;
      o.camera_rate_hz = c.rate_hz;
      vine::nodes::SerialFeatureNode node(o, vine::visp::toVispCamera(c), bus);
      std::cout << "source: serial tracker on " << o.device << " at " << o.baud << " baud" << std::endl;
      vine::app::LoopOptions loop;
      loop.rate_hz = rate_hz;
      loop.realtime_priority = realtime_priority;
      loop.health = {"vine-tracker", [&] { return node.badLines(); },
                     [&] { return std::string(node.published() == 0 ? "waiting" : node.lastFeature().valid ? "tracking" : "lost"); }};
      vine::app::runLoop(bus, loop, [&](std::int64_t now) { node.step(now); });
      std::cout << "vine-tracker: " << node.published() << " features, " << node.badLines() << " bad lines, "
                << node.sequenceGaps() << " sequence gaps" << std::endl;
      return;
    }
    std::unique_ptr<vine::nodes::TrackerNode> node = vine::app::makeTrackerNode(tracking, vine::visp::toVispCamera(c), c.width, c.height, bus);
    std::cout << "camera: " << camera_path << " px " << c.px << " u0 " << c.u0 << " v0 " << c.v0 << "\nsource: "
              << node->source().describe() << "\ntracker: " << tracking.tracker << std::endl;
    std::unique_ptr<vine::visp::CameraDisplay> display;
    if (tracking.display) display = std::make_unique<vine::visp::CameraDisplay>("vine-tracker");
    vine::app::LoopOptions loop;
    loop.rate_hz = rate_hz;
    loop.realtime_priority = realtime_priority;
    loop.input_ready = [&] { return node->framePending(); };
    loop.health = {"vine-tracker", nullptr,
                   [&] { return std::string(node->published() == 0 ? "waiting" : node->tracker().tracking() ? "tracking" : "lost"); }};
    vine::app::runLoop(bus, loop, [&](std::int64_t now) {
      if (node->step(now) && display) {
        display->show(node->lastImage(), trackerOverlay(*node));
        if (const std::optional<Eigen::Vector2d> click = display->click()) {
          node->designate(vine::visp::Designation{*click, tracking.box_px}, tracking.target_id);
        }
        if (display->key() == vine::visp::OperatorKey::kQuit) vine::app::requestStop();
      }
      if (node->source().finished()) vine::app::requestStop();
    });
    std::cout << "vine-tracker: " << node->published() << " features, " << node->tracker().acquisitions()
              << " acquisitions" << (display && display->opened() ? ", display opened" : "") << std::endl;
  });
}
