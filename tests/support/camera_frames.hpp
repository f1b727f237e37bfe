#pragma once
// A BGR OpenCV image as the camera_image_t the simulator publishes on VINE_CAMERA (tests that
// draw their own frames).
#include <opencv2/core.hpp>

#include "vine_lcm/camera_image_t.hpp"

namespace vine::testing {

inline vine_lcm::camera_image_t bgrCameraImage(const cv::Mat& bgr, std::int64_t utime, std::int64_t sequence = 0) {
  vine_lcm::camera_image_t m{};
  m.utime = utime;
  m.sequence = sequence;
  m.width = bgr.cols;
  m.height = bgr.rows;
  m.channels = 3;
  m.data_size = static_cast<std::int32_t>(bgr.total() * bgr.elemSize());
  m.data.assign(bgr.data, bgr.data + m.data_size);
  return m;
}

}  // namespace vine::testing
