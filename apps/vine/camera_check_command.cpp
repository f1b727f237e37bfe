// `vine camera check --device DEV`: what a V4L2 capture device delivers: its options; the
// work is vine::tools' (tools/include/vine/tools/camera_check.hpp).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

#include "cli_support.hpp"
#include "vine/tools/camera_check.hpp"

namespace vine::cli {

void addCameraCheck(CLI::App* camera) {
  auto o = std::make_shared<tools::CameraCheckOptions>();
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
    if (!tools::checkCamera(*o, stdout)) throw CheckFailed{};
  });
}

}  // namespace vine::cli
