#include "vine/camera_calibration/camera_commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <regex>

#include "vine/camera_calibration/chessboard_views.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/sim/chessboard_view.hpp"
#include "vine/visp/camera_file.hpp"

namespace vine::camcal {
namespace {

namespace fs = std::filesystem;

bool isImageFile(const fs::path& p) {
  static const std::regex kImage(R"(\.(png|jpe?g|bmp|pgm|ppm|tiff?)$)", std::regex::icase);
  return std::regex_search(p.filename().string(), kImage);
}

std::string pngBytes(const cv::Mat& image, const std::string& path) {
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", image, png)) throw InvalidInput(path + ": PNG encoding failed");
  return std::string(png.begin(), png.end());
}


std::string requireCameraName(const std::string& name) {
  if (!std::regex_match(name, std::regex(R"([A-Za-z0-9_.-]+)"))) {
    throw InvalidInput("--name: '" + name + "' must be letters, digits, '_', '.' or '-'");
  }
  return name;
}

std::string withSuffix(const std::string& path, const std::string& suffix) {
  fs::path p(path);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

void writeCheckViews(const CameraCalibrateOptions& o, const BoardSize& board, const std::vector<Frame>& frames,
                     const std::vector<View>& views, const std::vector<std::size_t>& frame_of_view,
                     const CalibrationResult& result, nlohmann::json& report) {
  fs::create_directories(o.check_dir);
  nlohmann::json checked = nlohmann::json::array();
  const std::size_t step = std::max<std::size_t>(1, views.size() / static_cast<std::size_t>(o.check_views));
  for (std::size_t i = 0; i < views.size() && static_cast<int>(checked.size()) < o.check_views; i += step) {
    cv::Mat undistorted;
    cv::cvtColor(undistortView(frames[frame_of_view[i]].grey, result.camera, o.check_hfov_deg), undistorted,
                 cv::COLOR_GRAY2BGR);
    const std::string path = (fs::path(o.check_dir) / ("undistorted_" + std::to_string(checked.size()) + ".png")).string();
    writePng(path, undistorted);
    checked.push_back({{"image", views[i].name},
                       {"undistorted", path},
                       {"straightness_rms_px", straightnessRmsPx(views[i], board, o.square_m, result.camera, o.check_hfov_deg)}});
  }
  report["check"] = checked;
}

struct DetectedViews {
  std::vector<View> views;
  std::vector<std::size_t> frame_of_view;  // index into the frames
  nlohmann::json without_board = nlohmann::json::array();
};

DetectedViews detectViews(const std::vector<Frame>& frames, const BoardSize& board) {
  DetectedViews d;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    std::vector<cv::Point2f> corners = findChessboard(frames[i].grey, board);
    if (corners.empty()) {
      d.without_board.push_back(frames[i].name);
      continue;
    }
    d.views.push_back({frames[i].name, std::move(corners)});
    d.frame_of_view.push_back(i);
  }
  return d;
}

nlohmann::json calibrationReport(const CalibrationResult& result, const DetectedViews& detected, std::size_t images,
                                 double reach_deg) {
  const std::array<double, 5>& k = result.camera.kb_coefficients;
  nlohmann::json per_view = nlohmann::json::array();
  for (const ViewResult& v : result.views) per_view.push_back({{"image", v.name}, {"rms_px", v.rms_px}, {"used", v.used}});
  return {{"px", result.camera.px}, {"py", result.camera.py}, {"u0", result.camera.u0}, {"v0", result.camera.v0},
          {"k", {k[0], k[1], k[2], k[3]}}, {"rms_px", result.rms_px}, {"views_used", result.viewsUsed()},
          {"views_rejected", result.viewsRejected()}, {"images", images}, {"images_without_board", detected.without_board},
          {"rounds", result.rounds}, {"max_corner_angle_deg", reach_deg}, {"views", per_view}};
}

/// The ViSP XML file, the coverage picture and the camera YAML (last), each replaced whole.
nlohmann::json writeCalibrationFiles(const CameraCalibrateOptions& o, const CalibrationResult& result,
                                     const std::vector<View>& views) {
  const std::string xml = o.xml.empty() ? withSuffix(o.output, ".xml") : o.xml;
  const std::string coverage = o.coverage.empty() ? withSuffix(o.output, "_coverage.png") : o.coverage;
  const std::string coverage_png = pngBytes(coveragePicture(result, views), coverage);
  visp::writeCameraXml(result.camera, xml + ".tmp");
  fs::rename(xml + ".tmp", xml);
  io::writeTextFileAtomically(coverage, coverage_png);
  io::writeTextFileAtomically(
      o.output, visp::cameraYamlText(result.camera, "Written by vine camera calibrate from " + o.images + " (" + o.board +
                                                        " board, " + std::to_string(result.viewsUsed()) + " views, rms " +
                                                        io::formatNumber(result.rms_px) + " px)."));
  return {o.output, xml, coverage};
}

KannalaBrandtCamera cameraLike(const CameraCalibrateOptions& o, const cv::Mat& image) {
  KannalaBrandtCamera like;
  like.name = requireCameraName(o.name.empty() ? fs::path(o.output).stem().string() : o.name);
  like.width = static_cast<unsigned>(image.cols);
  like.height = static_cast<unsigned>(image.rows);
  like.fov_deg = o.fov_deg;
  like.rate_hz = o.rate_hz;
  return like;
}

}  // namespace

void writePng(const std::string& path, const cv::Mat& image) { io::writeTextFileAtomically(path, pngBytes(image, path)); }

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

CameraCalibrateRun calibrateCamera(const CameraCalibrateOptions& o) {
  const BoardSize board = parseBoardSize(o.board, "--board");
  if (!(o.square_m > 0.0 && std::isfinite(o.square_m))) throw InvalidInput("--square-m: must be finite and > 0");
  if (o.every < 1) throw InvalidInput("--every: must be >= 1");
  const std::vector<Frame> frames = readFrames(o.images, o.every);
  const DetectedViews detected = detectViews(frames, board);
  if (detected.views.empty()) {
    throw InvalidInput(o.images + ": no " + o.board + " board found in any of the " + std::to_string(frames.size()) + " image(s)");
  }
  CalibrationResult result;
  try {
    result = calibrateFisheye(detected.views, board, o.square_m, cameraLike(o, frames.front().grey), o.calibration);
  } catch (const InvalidInput& e) {
    throw InvalidInput(o.images + ": " + e.what());
  }
  result.camera.validate();
  CameraCalibrateRun run;
  run.max_corner_angle_deg = maxCornerAngleDeg(result, detected.views);
  run.corners_miss_outer_field = run.max_corner_angle_deg < 0.5 * o.fov_deg - kCoverageSlackDeg;
  run.report = calibrationReport(result, detected, frames.size(), run.max_corner_angle_deg);
  run.passed = result.rms_px <= o.max_rms_px;
  if (!run.passed) return run;
  run.report["written"] = writeCalibrationFiles(o, result, detected.views);
  if (!o.check_dir.empty()) writeCheckViews(o, board, frames, detected.views, detected.frame_of_view, result, run.report);
  return run;
}

nlohmann::json synthesizeChessboardViews(const ChessboardSynthesisOptions& o) {
  const BoardSize size = parseBoardSize(o.board, "--board");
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
    const BoardPose pose = chessboardViewPose(i, o.views, o.max_angle_deg, camera, board, pose_rng);
    renderer.render(board, pose.R_CameraBoard, pose.p_CameraBoard_Camera, grey);
    cv::Mat image(static_cast<int>(camera.intrinsics().height), static_cast<int>(camera.intrinsics().width), CV_8UC1, grey.data());
    if (o.noise_dn > 0.0) addPixelNoise(grey, o.noise_dn, noise_rng);
    char name[32];
    std::snprintf(name, sizeof name, "view_%03d.png", i);
    const std::string path = (fs::path(o.out) / name).string();
    writePng(path, image);
    written.push_back(path);
  }
  return {{"camera", o.camera}, {"board", o.board}, {"square_m", o.square_m}, {"views", written}};
}

}  // namespace vine::camcal
