// `vine camera calibrate | synthesize | capture`: fisheye intrinsics of the tip camera from
// chessboard views (docs/camera_calibration.md).
#include <visp3/core/vpDisplay.h>
#include <visp3/core/vpImage.h>
#include <visp3/gui/vpDisplayX.h>
#include <visp3/sensor/vpV4l2Grabber.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <regex>

#include "cli_support.hpp"
#include "vine/camera_calibration/chessboard_views.hpp"
#include "vine/camera_calibration/fisheye_calibration.hpp"
#include "vine/demand.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/sim/chessboard_view.hpp"

namespace vine::cli {
namespace {

namespace fs = std::filesystem;
constexpr double kCoverageSlackDeg = 15.0;  // warn when corners stop this far inside the field's edge

struct Frame {
  std::string name;
  cv::Mat grey;
};

bool isImageFile(const fs::path& p) {
  static const std::regex kImage(R"(\.(png|jpe?g|bmp|pgm|ppm|tiff?)$)", std::regex::icase);
  return std::regex_search(p.filename().string(), kImage);
}

/// Every image of a folder (sorted by name) or every `every`-th frame of a video, grey.
std::vector<Frame> readFrames(const std::string& source, int every) {
  std::vector<Frame> frames;
  if (fs::is_directory(source)) {
    std::vector<fs::path> paths;
    for (const fs::directory_entry& e : fs::directory_iterator(source)) {
      if (e.is_regular_file() && isImageFile(e.path())) paths.push_back(e.path());
    }
    std::sort(paths.begin(), paths.end());
    if (paths.empty()) throw InvalidInput(source + ": no images (.png, .jpg, .bmp, .pgm, .tif) in the folder");
    for (const fs::path& p : paths) {
      cv::Mat grey = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
      if (grey.empty()) throw InvalidInput(p.string() + ": cannot read the image");
      frames.push_back({p.string(), grey});
    }
  } else {
    if (!fs::is_regular_file(source)) throw InvalidInput(source + ": no such folder or video file");
    cv::VideoCapture video(source);
    if (!video.isOpened()) throw InvalidInput(source + ": cannot open as a video");
    cv::Mat frame;
    for (int index = 0; video.read(frame); ++index) {
      if (index % every != 0) continue;
      cv::Mat grey = frame.clone();
      if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
      frames.push_back({source + "#" + std::to_string(index), grey});
    }
    if (frames.empty()) throw InvalidInput(source + ": no frames could be read from the video");
  }
  for (const Frame& f : frames) {
    if (f.grey.size() != frames.front().grey.size()) {
      throw InvalidInput(f.name + ": image size " + std::to_string(f.grey.cols) + "x" + std::to_string(f.grey.rows) +
                         " differs from the first image's " + std::to_string(frames.front().grey.cols) + "x" +
                         std::to_string(frames.front().grey.rows));
    }
  }
  return frames;
}

std::string pngBytes(const cv::Mat& image, const std::string& path) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw InvalidInput(path + ": PNG encoding failed");
  return std::string(png.begin(), png.end());
}

void writePng(const std::string& path, const cv::Mat& image) { io::writeTextFileAtomically(path, pngBytes(image, path)); }

std::string requireCameraName(const std::string& name) {
  if (!std::regex_match(name, std::regex(R"([A-Za-z0-9_.-]+)"))) {
    throw InvalidInput("--name: '" + name + "' must be letters, digits, '_', '.' or '-'");
  }
  return name;
}

// ---- calibrate ---------------------------------------------------------------------------

struct CalibrateOptions {
  std::string images, board = "9x6", output, xml, coverage, name, check_dir;
  double square_m = 0.0, fov_deg = 170.0, rate_hz = 30.0, max_rms_px = 1.0, check_hfov_deg = 140.0;
  int every = 15, check_views = 4;
  camcal::CalibrationOptions calibration;
};

std::string withSuffix(const std::string& path, const std::string& suffix) {
  fs::path p(path);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

void writeCheckViews(const CalibrateOptions& o, const camcal::BoardSize& board, const std::vector<Frame>& frames,
                     const std::vector<camcal::View>& views, const std::vector<std::size_t>& frame_of_view,
                     const camcal::CalibrationResult& result, nlohmann::json& report) {
  fs::create_directories(o.check_dir);
  nlohmann::json checked = nlohmann::json::array();
  const std::size_t step = std::max<std::size_t>(1, views.size() / static_cast<std::size_t>(o.check_views));
  for (std::size_t i = 0; i < views.size() && static_cast<int>(checked.size()) < o.check_views; i += step) {
    cv::Mat undistorted;
    cv::cvtColor(camcal::undistortView(frames[frame_of_view[i]].grey, result.camera, o.check_hfov_deg), undistorted,
                 cv::COLOR_GRAY2BGR);
    const std::string path = (fs::path(o.check_dir) / ("undistorted_" + std::to_string(checked.size()) + ".png")).string();
    writePng(path, undistorted);
    checked.push_back({{"image", views[i].name},
                       {"undistorted", path},
                       {"straightness_rms_px", camcal::straightnessRmsPx(views[i], board, o.square_m, result.camera, o.check_hfov_deg)}});
  }
  report["check"] = checked;
}

struct DetectedViews {
  std::vector<camcal::View> views;
  std::vector<std::size_t> frame_of_view;  // index into the frames
  nlohmann::json without_board = nlohmann::json::array();
};

DetectedViews detectViews(const std::vector<Frame>& frames, const camcal::BoardSize& board) {
  DetectedViews d;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    std::vector<cv::Point2f> corners = camcal::findChessboard(frames[i].grey, board);
    if (corners.empty()) {
      d.without_board.push_back(frames[i].name);
      continue;
    }
    d.views.push_back({frames[i].name, std::move(corners)});
    d.frame_of_view.push_back(i);
  }
  return d;
}

nlohmann::json calibrationReport(const camcal::CalibrationResult& result, const DetectedViews& detected, std::size_t images,
                                 double reach_deg) {
  const std::array<double, 5>& k = result.camera.kb_coefficients;
  nlohmann::json per_view = nlohmann::json::array();
  for (const camcal::ViewResult& v : result.views) per_view.push_back({{"image", v.name}, {"rms_px", v.rms_px}, {"used", v.used}});
  return {{"px", result.camera.px}, {"py", result.camera.py}, {"u0", result.camera.u0}, {"v0", result.camera.v0},
          {"k", {k[0], k[1], k[2], k[3]}}, {"rms_px", result.rms_px}, {"views_used", result.viewsUsed()},
          {"views_rejected", result.viewsRejected()}, {"images", images}, {"images_without_board", detected.without_board},
          {"rounds", result.rounds}, {"max_corner_angle_deg", reach_deg}, {"views", per_view}};
}

/// The ViSP XML file, the coverage picture and the camera YAML (last), each replaced whole.
nlohmann::json writeCalibrationFiles(const CalibrateOptions& o, const camcal::CalibrationResult& result,
                                     const std::vector<camcal::View>& views) {
  const std::string xml = o.xml.empty() ? withSuffix(o.output, ".xml") : o.xml;
  const std::string coverage = o.coverage.empty() ? withSuffix(o.output, "_coverage.png") : o.coverage;
  const std::string coverage_png = pngBytes(camcal::coveragePicture(result, views), coverage);
  visp::writeCameraXml(result.camera, xml + ".tmp");
  fs::rename(xml + ".tmp", xml);
  io::writeTextFileAtomically(coverage, coverage_png);
  io::writeTextFileAtomically(
      o.output, visp::formatCameraYaml(result.camera, "Written by vine camera calibrate from " + o.images + " (" + o.board +
                                                        " board, " + std::to_string(result.viewsUsed()) + " views, rms " +
                                                        io::formatNumber(result.rms_px) + " px)."));
  return {o.output, xml, coverage};
}

KannalaBrandtCamera cameraLike(const CalibrateOptions& o, const cv::Mat& image) {
  KannalaBrandtCamera like;
  like.name = requireCameraName(o.name.empty() ? fs::path(o.output).stem().string() : o.name);
  like.width = static_cast<unsigned>(image.cols);
  like.height = static_cast<unsigned>(image.rows);
  like.fov_deg = o.fov_deg;
  like.rate_hz = o.rate_hz;
  return like;
}

void runCalibrate(const CalibrateOptions& o) {
  const camcal::BoardSize board = camcal::parseBoardSize(o.board, "--board");
  if (!(o.square_m > 0.0 && std::isfinite(o.square_m))) throw InvalidInput("--square-m: must be finite and > 0");
  if (o.every < 1) throw InvalidInput("--every: must be >= 1");
  const std::vector<Frame> frames = readFrames(o.images, o.every);
  const DetectedViews detected = detectViews(frames, board);
  if (detected.views.empty()) {
    throw InvalidInput(o.images + ": no " + o.board + " board found in any of the " + std::to_string(frames.size()) + " image(s)");
  }
  camcal::CalibrationResult result;
  try {
    result = camcal::calibrateFisheye(detected.views, board, o.square_m, cameraLike(o, frames.front().grey), o.calibration);
  } catch (const InvalidInput& e) {
    throw InvalidInput(o.images + ": " + e.what());
  }
  result.camera.validate();
  const double reach_deg = camcal::maxCornerAngleDeg(result, detected.views);
  nlohmann::json report = calibrationReport(result, detected, frames.size(), reach_deg);
  if (reach_deg < 0.5 * o.fov_deg - kCoverageSlackDeg) {
    std::cerr << "vine: warning: corners reach only " << reach_deg << " deg off axis of the " << 0.5 * o.fov_deg
              << " deg half field: beyond that the model is extrapolated; add views near the edge (see the coverage picture)"
              << std::endl;
  }
  if (result.rms_px > o.max_rms_px) {
    printJson(report);
    std::cerr << "vine: calibration failed: rms reprojection error " << result.rms_px << " px is above --max-rms-px "
              << o.max_rms_px << "; nothing written" << std::endl;
    throw CheckFailed{};
  }
  report["written"] = writeCalibrationFiles(o, result, detected.views);
  if (!o.check_dir.empty()) writeCheckViews(o, board, frames, detected.views, detected.frame_of_view, result, report);
  printJson(report);
}

// ---- synthesize --------------------------------------------------------------------------

struct SynthesizeOptions {
  std::string camera = "config/cameras/tip_fisheye_170.yaml", board = "9x6", out;
  double square_m = 0.03, noise_dn = 1.0, max_angle_deg = 88.0;
  int views = 24, samples = 8;
  unsigned seed = 1;
};

void runSynthesize(const SynthesizeOptions& o) {
  const camcal::BoardSize size = camcal::parseBoardSize(o.board, "--board");
  if (!(o.square_m > 0.0 && std::isfinite(o.square_m))) throw InvalidInput("--square-m: must be finite and > 0");
  sim::Chessboard board;
  board.inner_cols = size.cols;
  board.inner_rows = size.rows;
  board.square_m = o.square_m;
  board.margin_m = 0.6 * o.square_m;
  board.validate();
  if (o.views < 1 || o.views > 1000) throw InvalidInput("--views: must be in 1..1000");
  if (o.samples < 1 || o.samples > 64) throw InvalidInput("--samples: must be in 1..64");
  if (!(o.noise_dn >= 0.0)) throw InvalidInput("--noise-dn: must be >= 0");
  const visp::FisheyeCamera camera(visp::loadCamera(o.camera));
  const sim::ChessboardRenderer renderer(camera, o.samples);
  fs::create_directories(o.out);
  sim::RandomStream pose_rng(o.seed), noise_rng(o.seed, sim::StreamId::kCamera);
  std::vector<std::uint8_t> grey;
  nlohmann::json written = nlohmann::json::array();
  for (int i = 0; i < o.views; ++i) {
    const camcal::BoardPose pose = camcal::chessboardViewPose(i, o.views, o.max_angle_deg, camera, board, pose_rng);
    renderer.render(board, pose.R_CameraBoard, pose.p_CameraBoard_Camera, grey);
    cv::Mat image(static_cast<int>(camera.intrinsics().height), static_cast<int>(camera.intrinsics().width), CV_8UC1, grey.data());
    if (o.noise_dn > 0.0) camcal::addPixelNoise(grey, o.noise_dn, noise_rng);
    char name[32];
    std::snprintf(name, sizeof name, "view_%03d.png", i);
    const std::string path = (fs::path(o.out) / name).string();
    writePng(path, image);
    written.push_back(path);
  }
  printJson({{"camera", o.camera}, {"board", o.board}, {"square_m", o.square_m}, {"views", written}});
}

// ---- capture -----------------------------------------------------------------------------

struct CaptureOptions {
  std::string device = "/dev/video0", board = "9x6", images;
};

void runCapture(const CaptureOptions& o) {
  const camcal::BoardSize board = camcal::parseBoardSize(o.board, "--board");
  if (!fs::exists(o.device)) throw InvalidInput(o.device + ": no such camera device");
  vpImage<unsigned char> I;
  vpV4l2Grabber grabber;
  grabber.setDevice(o.device);
  grabber.setScale(1);
  try {
    grabber.open(I);
    grabber.acquire(I);
  } catch (const vpException& e) {
    throw InvalidInput(o.device + ": cannot open the camera: " + e.getMessage());
  }
  if (std::getenv("DISPLAY") == nullptr) throw InvalidInput("no X display for the capture window (DISPLAY is not set)");
  fs::create_directories(o.images);
  vpDisplayX display(I, 0, 0, "vine camera capture: space keeps a view, q quits");
  int kept = 0;
  for (bool running = true; running;) {
    grabber.acquire(I);
    const cv::Mat grey(static_cast<int>(I.getHeight()), static_cast<int>(I.getWidth()), CV_8UC1, I.bitmap);
    const std::vector<cv::Point2f> corners = camcal::findChessboard(grey, board);
    vpDisplay::display(I);
    for (const cv::Point2f& p : corners) vpDisplay::displayCross(I, vpImagePoint(p.y, p.x), 8, vpColor::green, 2);
    vpDisplay::displayText(I, 15, 10, (corners.empty() ? "no board" : "board found") + std::string(": space keeps (") +
                                          std::to_string(kept) + " kept), q quits", vpColor::red);
    vpDisplay::flush(I);
    std::string key;
    if (vpDisplay::getKeyboardEvent(I, key, false)) {
      if (key == "q" || key == "\x1b") running = false;
      if ((key == " " || key == "k") && !corners.empty()) {
        char name[32];
        std::snprintf(name, sizeof name, "view_%03d.png", kept++);
        writePng((fs::path(o.images) / name).string(), grey.clone());
      }
    }
  }
  printJson({{"device", o.device}, {"kept", kept}, {"images", o.images}});
}

void addCalibrate(CLI::App* camera) {
  auto o = std::make_shared<CalibrateOptions>();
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
  auto o = std::make_shared<SynthesizeOptions>();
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
  s->callback([o] { runSynthesize(*o); });
}

void addCapture(CLI::App* camera) {
  auto o = std::make_shared<CaptureOptions>();
  CLI::App* c = camera->add_subcommand("capture", "Keep chessboard views from a live V4L2 camera (X display)");
  c->add_option("--device", o->device, "V4L2 device")->capture_default_str();
  c->add_option("--board", o->board, "Inner corners COLSxROWS")->capture_default_str();
  c->add_option("--images", o->images, "Folder to save kept views into")->required();
  c->callback([o] { runCapture(*o); });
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
