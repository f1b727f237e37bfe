#pragma once
// The work of `vine camera check` (apps/vine/camera_check_command.cpp holds its options): what
// a V4L2 capture device delivers once set as the tracker would set it (input, pixel format,
// the camera file's size, frame rate, each read back), then frames timed by the driver's
// capture stamps: measured frame rate, the jitter of the intervals, and the delay from capture
// to the frame being dequeued. A line a measure, written to `report`.
#include <cstdio>
#include <string>

#include "vine/visp/v4l2_camera.hpp"

namespace vine::tools {

struct CameraCheckOptions {
  std::string device = "/dev/video0";
  std::string camera;  // camera YAML: size and rate from it
  visp::V4l2Options v4l2;
  int frames = 90;
  double timeout_s = 2.0;
};

/// True when frames came and the measured rate is within 5 % of the rate set.
bool checkCamera(CameraCheckOptions options, std::FILE* report);

}  // namespace vine::tools
