// `vine camera check --device DEV`: what a V4L2 capture device delivers once set as the
// tracker would set it (input, pixel format, the camera file's size, frame rate, each read
// back), then frames timed by the driver's capture stamps: measured frame rate, the jitter
// of the intervals, and the delay from capture to the frame being dequeued.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numeric>
#include <vector>

#include "cli_support.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/demand.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/visp/v4l2_camera.hpp"

namespace vine::cli {
namespace {

struct CameraCheckOptions {
  std::string device = "/dev/video0";
  std::string camera;  // camera YAML: size and rate from it
  visp::V4l2Options v4l2;
  int frames = 90;
  double timeout_s = 2.0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

int runCameraCheck(CameraCheckOptions o) {
  if (!o.camera.empty()) {
    const KannalaBrandtCamera c = visp::loadCameraYaml(o.camera);
    o.v4l2.width = c.width;
    o.v4l2.height = c.height;
    o.v4l2.fps = c.rate_hz;
  }
  visp::V4l2Camera camera(o.device, o.v4l2);
  const visp::V4l2Settings& s = camera.settings();
  std::printf("device: %s (driver %s, card '%s', input %d '%s')\n", o.device.c_str(), s.driver.c_str(), s.card.c_str(),
              s.input, s.input_name.c_str());
  std::printf("format: %s %ux%u at %.3f fps (requested %s %ux%u at %.3f fps)\n", s.pixel_format.c_str(), s.width,
              s.height, s.fps, o.v4l2.pixel_format.c_str(), o.v4l2.width, o.v4l2.height, o.v4l2.fps);
  std::printf("timestamps: %s\n", s.monotonic_timestamps ? "driver capture time (monotonic, moved to the system clock)"
                                                         : "dequeue time (the driver gives no monotonic stamps)");
  vpImage<unsigned char> grey;
  std::vector<std::int64_t> stamps;
  std::vector<double> delays_ms;
  while (static_cast<int>(stamps.size()) < o.frames) {
    std::int64_t utime = 0;
    if (!camera.grab(grey, utime, static_cast<int>(o.timeout_s * 1000))) {
      std::printf("FAIL  no frame within %.1f s after %zu frames\n", o.timeout_s, stamps.size());
      return 1;
    }
    delays_ms.push_back((app::wallClockUtime() - utime) * 1e-3);
    stamps.push_back(utime);
  }
  std::vector<double> intervals_ms;
  for (std::size_t k = 1; k < stamps.size(); ++k) intervals_ms.push_back((stamps[k] - stamps[k - 1]) * 1e-3);
  const double mean = std::accumulate(intervals_ms.begin(), intervals_ms.end(), 0.0) / std::max<std::size_t>(1, intervals_ms.size());
  double sq = 0.0, worst = 0.0;
  for (double i : intervals_ms) {
    sq += (i - mean) * (i - mean);
    worst = std::max(worst, std::abs(i - mean));
  }
  const double fps = mean > 0 ? 1e3 / mean : 0.0;
  std::printf("frames: %zu, measured %.3f fps (mean interval %.3f ms)\n", stamps.size(), fps, mean);
  std::printf("timestamp jitter: std %.3f ms, max |deviation| %.3f ms\n", std::sqrt(sq / std::max<std::size_t>(1, intervals_ms.size())), worst);
  std::printf("capture to dequeue: median %.3f ms\n", median(delays_ms));
  std::printf("corrupt frames: %lld\n", static_cast<long long>(camera.corruptFrames()));
  const bool rate_ok = std::abs(fps - s.fps) <= 0.05 * s.fps;
  std::printf("%s  frame rate %.3f fps against the %.3f set\n", rate_ok ? "PASS" : "FAIL", fps, s.fps);
  return rate_ok ? 0 : 1;
}

}  // namespace

void addCameraCheck(CLI::App* camera) {
  auto o = std::make_shared<CameraCheckOptions>();
  CLI::App* c = camera->add_subcommand("check", "What a V4L2 camera delivers: size, format, measured fps, timestamp jitter");
  c->add_option("--device", o->device, "V4L2 device")->capture_default_str();
  c->add_option("--camera", o->camera, "Camera YAML: check its image_width x image_height and rate_hz");
  c->add_option("--input", o->v4l2.input, "Capture input index")->capture_default_str();
  c->add_option("--format", o->v4l2.pixel_format, "Pixel format")->capture_default_str()->check(CLI::IsMember({"YUYV", "MJPG"}));
  c->add_option("--width", o->v4l2.width, "Frame width (without --camera)")->capture_default_str();
  c->add_option("--height", o->v4l2.height, "Frame height (without --camera)")->capture_default_str();
  c->add_option("--fps", o->v4l2.fps, "Frame rate to set (without --camera)")->capture_default_str();
  c->add_option("--frames", o->frames, "Frames to time")->capture_default_str()->check(CLI::Range(2, 100000));
  c->callback([o] {
    if (runCameraCheck(*o) != 0) throw CheckFailed{};
  });
}

}  // namespace vine::cli
