#include "vine/tools/camera_check.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "vine/app/process_loop.hpp"
#include "vine/sample_statistics.hpp"
#include "vine/visp/camera_file.hpp"

namespace vine::tools {

bool checkCamera(CameraCheckOptions o, std::FILE* report) {
  if (!o.camera.empty()) {
    const KannalaBrandtCamera c = visp::loadCameraYaml(o.camera);
    o.v4l2.width = c.width;
    o.v4l2.height = c.height;
    o.v4l2.fps = c.rate_hz;
  }
  visp::V4l2Camera camera(o.device, o.v4l2);
  const visp::V4l2Settings& s = camera.settings();
  std::fprintf(report, "device: %s (driver %s, card '%s', input %d '%s')\n", o.device.c_str(), s.driver.c_str(), s.card.c_str(),
              s.input, s.input_name.c_str());
  std::fprintf(report, "format: %s %ux%u at %.3f fps (requested %s %ux%u at %.3f fps)\n", s.pixel_format.c_str(), s.width,
              s.height, s.fps, o.v4l2.pixel_format.c_str(), o.v4l2.width, o.v4l2.height, o.v4l2.fps);
  std::fprintf(report, "timestamps: %s\n", s.monotonic_timestamps ? "driver capture time (monotonic, moved to the system clock)"
                                                         : "dequeue time (the driver gives no monotonic stamps)");
  vpImage<unsigned char> grey;
  std::vector<std::int64_t> stamps;
  std::vector<double> delays_ms;
  while (static_cast<int>(stamps.size()) < o.frames) {
    std::int64_t utime = 0;
    if (!camera.grab(grey, utime, static_cast<int>(o.timeout_s * 1000))) {
      std::fprintf(report, "FAIL  no frame within %.1f s after %zu frames\n", o.timeout_s, stamps.size());
      return false;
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
  std::fprintf(report, "frames: %zu, measured %.3f fps (mean interval %.3f ms)\n", stamps.size(), fps, mean);
  std::fprintf(report, "timestamp jitter: std %.3f ms, max |deviation| %.3f ms\n", std::sqrt(sq / std::max<std::size_t>(1, intervals_ms.size())), worst);
  std::fprintf(report, "capture to dequeue: median %.3f ms\n", medianOf(delays_ms));
  std::fprintf(report, "corrupt frames: %lld\n", static_cast<long long>(camera.corruptFrames()));
  const bool rate_ok = std::abs(fps - s.fps) <= 0.05 * s.fps;
  std::fprintf(report, "%s  frame rate %.3f fps against the %.3f set\n", rate_ok ? "PASS" : "FAIL", fps, s.fps);
  return rate_ok;
}


}  // namespace vine::tools
