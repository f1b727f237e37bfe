#pragma once
// Frames for the tracker tests: the simulator's rendering of a shipped scenario (the tip
// camera's view, grey) with a textured marker (seeded, smoothed noise: no repeated pattern)
// pasted at a known sub-pixel position, so that every frame's true target pixel is known.
#include <visp3/core/vpImage.h>

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>
#include <string>

#include "vine/sim/scenario_yaml.hpp"
#include "vine/sim/simulator.hpp"

namespace vine::testing {

class SyntheticFrames {
 public:
  static constexpr int kMarkerPx = 40;

  explicit SyntheticFrames(const std::string& scenario = "fig19_grow_to_light.yaml") {
    sim::Simulator simulator(sim::loadScenarioYaml(std::string(VINE_SOURCE_DIR) + "/config/scenarios/" + scenario));
    sim::CameraFrame frame;
    simulator.renderFrame(frame);
    const cv::Mat bgr(static_cast<int>(frame.height), static_cast<int>(frame.width), CV_8UC3, frame.bgr.data());
    cv::cvtColor(bgr, background_, cv::COLOR_BGR2GRAY);
    cv::Mat noise(kMarkerPx, kMarkerPx, CV_8UC1);
    cv::RNG rng(20261214);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(noise, marker_, cv::Size(0, 0), 1.5);
    cv::normalize(marker_, marker_, 10, 245, cv::NORM_MINMAX);
  }

  int width() const { return background_.cols; }
  int height() const { return background_.rows; }

  /// The frame with the marker centred at uv (sub-pixel), `scale` times its size, or none
  /// when `with_marker` is false.
  void render(const Eigen::Vector2d& uv, vpImage<unsigned char>& out, bool with_marker = true,
              double scale = 1.0) const {
    out.resize(static_cast<unsigned>(height()), static_cast<unsigned>(width()));
    cv::Mat dst(height(), width(), CV_8UC1, out.bitmap);
    background_.copyTo(dst);
    if (!with_marker) return;
    // Marker pixel (x, y) has its centre at (x, y); the marker's centre (half - 0.5) goes to uv.
    const double half = 0.5 * kMarkerPx - 0.5;
    const cv::Mat shift =
        (cv::Mat_<double>(2, 3) << scale, 0, uv.x() - scale * half, 0, scale, uv.y() - scale * half);
    cv::Mat warped, mask;
    cv::warpAffine(marker_, warped, shift, dst.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    cv::warpAffine(cv::Mat(marker_.size(), CV_8UC1, cv::Scalar(255)), mask, shift, dst.size(), cv::INTER_LINEAR,
                   cv::BORDER_CONSTANT, 0);
    for (int v = 0; v < dst.rows; ++v) {
      for (int u = 0; u < dst.cols; ++u) {
        const int a = mask.at<unsigned char>(v, u);
        if (a == 0) continue;  // warped already carries the weight a/255 of the marker
        dst.at<unsigned char>(v, u) =
            cv::saturate_cast<unsigned char>(warped.at<unsigned char>(v, u) + (255 - a) * dst.at<unsigned char>(v, u) / 255.0);
      }
    }
  }

 private:
  cv::Mat background_, marker_;
};

/// One set of frames per test executable (rendering the background takes a moment).
inline const SyntheticFrames& frames() {
  static const SyntheticFrames f;
  return f;
}

}  // namespace vine::testing
