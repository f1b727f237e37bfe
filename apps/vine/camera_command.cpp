// `vine camera calibrate | synthesize | capture`: fisheye intrinsics of the tip camera from
// chessboard views (docs/camera_calibration.md): the options; the work of calibrate,
// synthesize and capture is vine::camcal's (camera_calibration/include/vine/camera_calibration/camera_commands.hpp).
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "vine/camera_calibration/camera_commands.hpp"
#include "vine/demand.hpp"

namespace vine::cli {
namespace {

using camcal::CameraCalibrateOptions;
using camcal::ChessboardSynthesisOptions;

void runCalibrate(const CameraCalibrateOptions& o) {
  const camcal::CameraCalibrateRun run = camcal::calibrateCamera(o);
  if (run.corners_miss_outer_field) {
    std::cerr << "vine: warning: corners reach only " << run.max_corner_angle_deg << " deg off axis of the "
              << 0.5 * o.fov_deg
              << " deg half field: beyond that the model is extrapolated; add views near the edge (see the coverage picture)"
              << std::endl;
  }
  printJson(run.report);
  if (!run.passed) {
    std::cerr << "vine: calibration failed: rms reprojection error " << run.report.at("rms_px").get<double>()
              << " px is above --max-rms-px " << o.max_rms_px << "; nothing written" << std::endl;
    throw CheckFailed{};
  }
}

void addCalibrate(CLI::App* camera) {
  auto o = std::make_shared<CameraCalibrateOptions>();
  CLI::App* c = camera->add_subcommand("calibrate", "Fisheye (Kannala-Brandt) intrinsics from chessboard views");
  c->add_option("--images", o->images, "Folder of images (.png, .jpg, ...) or a video file")->required();
  c->add_option("--board", o->board, "Inner corners COLSxROWS, as OpenCV counts them")->required();
  c->add_option("--square-m", o->square_m, "Side of a square [m]")->required();
  c->add_option("--output", o->output, "Camera YAML to write (config/cameras format)")->required();
  c->add_option("--xml", o->xml, "ViSP XML camera file to write (default: OUTPUT with .xml)");
  c->add_option("--coverage", o->coverage, "Coverage picture PNG (default: OUTPUT_coverage.png)");
  c->add_option("--name", o->name, "Camera name in the files (default: OUTPUT's stem)");
  c->add_option("--fov-deg", o->fov_deg, "Field of view written to the YAML")->capture_default_str();
  c->add_option("--rate-hz", o->rate_hz, "Frame rate written to the YAML")->capture_default_str();
  c->add_option("--every", o->every, "Use every N-th frame of a video")->capture_default_str();
  c->add_option("--min-views", o->calibration.min_views, "Fewest views with the board")->capture_default_str();
  c->add_option("--reject-factor", o->calibration.reject_factor, "Drop views with error above FACTOR x median ...")
      ->capture_default_str();
  c->add_option("--reject-floor-px", o->calibration.reject_floor_px, "... and above this [px]")->capture_default_str();
  c->add_option("--max-rms-px", o->max_rms_px, "Fail (exit 1, nothing written) above this rms error")->capture_default_str();
  c->add_option("--check", o->check_dir, "Write undistorted (pinhole) views into this folder to look at");
  c->add_option("--check-views", o->check_views, "How many views --check writes")->capture_default_str();
  c->add_option("--check-hfov-deg", o->check_hfov_deg, "Horizontal field of the undistorted views")->capture_default_str();
  c->callback([o] { runCalibrate(*o); });
}

void addSynthesize(CLI::App* camera) {
  auto o = std::make_shared<ChessboardSynthesisOptions>();
  CLI::App* s = camera->add_subcommand("synthesize", "Render chessboard views through a known camera (simulator)");
  s->add_option("--camera", o->camera, "Camera YAML or ViSP XML")->capture_default_str();
  s->add_option("--board", o->board, "Inner corners COLSxROWS")->capture_default_str();
  s->add_option("--square-m", o->square_m, "Side of a square [m]")->capture_default_str();
  s->add_option("--views", o->views, "Number of views")->capture_default_str();
  s->add_option("--max-angle-deg", o->max_angle_deg, "Farthest board centre off the optical axis")->capture_default_str();
  s->add_option("--samples", o->samples, "Samples per pixel side on edges (anti-aliasing)")->capture_default_str();
  s->add_option("--noise-dn", o->noise_dn, "Gaussian pixel noise [DN]")->capture_default_str();
  s->add_option("--seed", o->seed, "Random seed of the poses and noise")->capture_default_str();
  s->add_option("--out", o->out, "Folder for view_NNN.png")->required();
  s->callback([o] { printJson(camcal::synthesizeChessboardViews(*o)); });
}

void addCapture(CLI::App* camera) {
  auto o = std::make_shared<camcal::ChessboardCaptureOptions>();
  CLI::App* c = camera->add_subcommand("capture", "Keep chessboard views from a live V4L2 camera (X display)");
  c->add_option("--device", o->device, "V4L2 device")->capture_default_str();
  c->add_option("--board", o->board, "Inner corners COLSxROWS")->capture_default_str();
  c->add_option("--images", o->images, "Folder to save kept views into")->required();
  c->callback([o] { printJson(camcal::captureChessboardViews(*o)); });
}

}  // namespace

void addCameraCheck(CLI::App* camera);

void addCameraCommands(CLI::App& app) {
  CLI::App* camera = app.add_subcommand("camera", "Tip camera: intrinsic calibration, device check");
  camera->require_subcommand(1);
  addCalibrate(camera);
  addSynthesize(camera);
  addCapture(camera);
  addCameraCheck(camera);  // camera_check_command.cpp
}

}  // namespace vine::cli
