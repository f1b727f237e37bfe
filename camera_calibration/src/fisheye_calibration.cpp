#include "vine/camera_calibration/fisheye_calibration.hpp"

#include <visp3/core/vpPixelMeterConversion.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <stdexcept>

#include "vine/demand.hpp"
#include "vine/visp/camera.hpp"
#include "vine/visp/fisheye_camera.hpp"

namespace vine::camcal {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::vector<cv::Point2d> toDouble(const std::vector<cv::Point2f>& points) {
  return std::vector<cv::Point2d>(points.begin(), points.end());
}

/// Smallest distance between neighbouring corners of the grid (pixels).
double smallestSquarePx(const std::vector<cv::Point2f>& corners, const BoardSize& board) {
  double smallest = 1e9;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) {
      const cv::Point2f p = corners[r * board.cols + c];
      if (c + 1 < board.cols) smallest = std::min(smallest, cv::norm(corners[r * board.cols + c + 1] - p));
      if (r + 1 < board.rows) smallest = std::min(smallest, cv::norm(corners[(r + 1) * board.cols + c] - p));
    }
  }
  return smallest;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

struct Fit {
  OpenCvFisheye model;
  std::vector<double> rms_px;  // per view in `active`
  double rms_px_all = 0.0;
};

Fit fitFisheye(const std::vector<View>& views, const std::vector<std::size_t>& active,
               const std::vector<cv::Point3d>& board, cv::Size size) {
  std::vector<std::vector<cv::Point3d>> object(active.size(), board);
  std::vector<std::vector<cv::Point2d>> image;
  for (std::size_t i : active) image.push_back(toDouble(views[i].corners));
  Fit fit;
  cv::Mat K, D;
  std::vector<cv::Vec3d> rvecs, tvecs;
  const int flags = cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW;
  try {
    cv::fisheye::calibrate(object, image, size, K, D, rvecs, tvecs, flags,
                           cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12));
  } catch (const cv::Exception& e) {
    throw std::runtime_error(std::string("cv::fisheye::calibrate failed: ") + e.what());
  }
  fit.model.K = cv::Matx33d(K);
  fit.model.D = cv::Vec4d(D);
  double sum_sq = 0.0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < active.size(); ++v) {
    std::vector<cv::Point2d> projected;
    cv::fisheye::projectPoints(object[v], projected, rvecs[v], tvecs[v], fit.model.K, fit.model.D);
    double view_sq = 0.0;
    for (std::size_t k = 0; k < projected.size(); ++k) {
      const cv::Point2d e = projected[k] - image[v][k];
      view_sq += e.dot(e);
    }
    fit.rms_px.push_back(std::sqrt(view_sq / projected.size()));
    sum_sq += view_sq;
    count += projected.size();
  }
  fit.rms_px_all = std::sqrt(sum_sq / count);
  return fit;
}

cv::Point pixelPoint(double u, double v) { return {static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v))}; }

}  // namespace

BoardSize parseBoardSize(const std::string& text, const std::string& option) {
  std::smatch m;
  if (!std::regex_match(text, m, std::regex(R"((\d+)x(\d+))"))) {
    throw InvalidInput(option + ": '" + text + "' is not COLSxROWS (inner corners, e.g. 9x6)");
  }
  BoardSize board{std::stoi(m[1].str()), std::stoi(m[2].str())};
  if (board.cols < 3 || board.rows < 3 || board.cols > 64 || board.rows > 64) {
    throw InvalidInput(option + ": '" + text + "': each count of inner corners must be in 3..64");
  }
  return board;
}

OpenCvFisheye toOpenCv(const KannalaBrandtCamera& c) {
  return {cv::Matx33d(c.px, 0, c.u0, 0, c.py, c.v0, 0, 0, 1),
          cv::Vec4d(c.kb_coefficients[0], c.kb_coefficients[1], c.kb_coefficients[2], c.kb_coefficients[3])};
}

KannalaBrandtCamera fromOpenCv(const OpenCvFisheye& f, const KannalaBrandtCamera& like) {
  KannalaBrandtCamera c = like;
  c.px = f.K(0, 0);
  c.py = f.K(1, 1);
  c.u0 = f.K(0, 2);
  c.v0 = f.K(1, 2);
  c.kb_coefficients = {f.D[0], f.D[1], f.D[2], f.D[3], 0.0};
  return c;
}

std::vector<cv::Point3d> boardPoints(const BoardSize& board, double square_m) {
  std::vector<cv::Point3d> points;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) points.emplace_back(c * square_m, r * square_m, 0.0);
  }
  return points;
}

std::vector<cv::Point2f> findChessboard(const cv::Mat& grey, const BoardSize& board) {
  std::vector<cv::Point2f> corners;
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
  if (!cv::findChessboardCorners(grey, board.cv(), corners, flags)) return {};
  // A window well inside the smallest square, so that no neighbouring corner enters it.
  const int half = std::clamp(static_cast<int>(0.35 * smallestSquarePx(corners, board)), 2, 8);
  cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-4));
  return corners;
}

int CalibrationResult::viewsUsed() const {
  return static_cast<int>(std::count_if(views.begin(), views.end(), [](const ViewResult& v) { return v.used; }));
}
int CalibrationResult::viewsRejected() const { return static_cast<int>(views.size()) - viewsUsed(); }

CalibrationResult calibrateFisheye(const std::vector<View>& views, const BoardSize& board, double square_m,
                                   const KannalaBrandtCamera& like, const CalibrationOptions& options) {
  if (static_cast<int>(views.size()) < options.min_views) {
    throw InvalidInput("too few views: the board was found in " + std::to_string(views.size()) + " image(s), need at least " +
                       std::to_string(options.min_views));
  }
  const std::vector<cv::Point3d> points = boardPoints(board, square_m);
  const cv::Size size(static_cast<int>(like.width), static_cast<int>(like.height));
  CalibrationResult result;
  for (const View& v : views) result.views.push_back({v.name});
  std::vector<std::size_t> active(views.size());
  std::iota(active.begin(), active.end(), 0);
  Fit fit;
  for (int round = 1;; ++round) {
    fit = fitFisheye(views, active, points, size);
    result.rounds = round;
    const double threshold = std::max(options.reject_factor * median(fit.rms_px), options.reject_floor_px);
    std::vector<std::size_t> kept;
    for (std::size_t a = 0; a < active.size(); ++a) {
      if (fit.rms_px[a] <= threshold) kept.push_back(active[a]);
    }
    if (kept.size() == active.size() || static_cast<int>(kept.size()) < options.min_views || round >= options.max_rounds) break;
    for (std::size_t a = 0; a < active.size(); ++a) {
      if (fit.rms_px[a] > threshold) {
        result.views[active[a]].used = false;
        result.views[active[a]].rejected_in_round = round;
        result.views[active[a]].rms_px = fit.rms_px[a];  // its error when it was dropped
      }
    }
    active = kept;
  }
  for (std::size_t a = 0; a < active.size(); ++a) result.views[active[a]].rms_px = fit.rms_px[a];
  result.rms_px = fit.rms_px_all;
  result.camera = fromOpenCv(fit.model, like);
  return result;
}

cv::Mat coveragePicture(const CalibrationResult& result, const std::vector<View>& views) {
  const KannalaBrandtCamera& c = result.camera;
  cv::Mat picture(static_cast<int>(c.height), static_cast<int>(c.width), CV_8UC3, cv::Scalar(40, 40, 40));
  const visp::FisheyeCamera camera(c);
  const double half_fov_deg = 0.5 * c.fov_deg;
  for (double angle_deg : {30.0, 60.0, 80.0, half_fov_deg}) {
    std::vector<cv::Point> ring;
    for (int i = 0; i <= 360; i += 2) {
      const double a = std::min(angle_deg, half_fov_deg - 1e-6) * kDeg, phi = i * kDeg;
      Eigen::Vector2d uv;
      if (camera.project({std::sin(a) * std::cos(phi), std::sin(a) * std::sin(phi), std::cos(a)}, uv)) {
        ring.push_back(pixelPoint(uv.x(), uv.y()));
      }
    }
    const bool edge = angle_deg == half_fov_deg;
    cv::polylines(picture, ring, true, edge ? cv::Scalar(200, 200, 200) : cv::Scalar(110, 110, 110), 1, cv::LINE_AA);
    if (!edge && !ring.empty()) {
      const std::string label = std::to_string(static_cast<int>(angle_deg)) + " deg";
      int baseline = 0;
      const cv::Size text = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline);
      cv::putText(picture, label, ring.front() + cv::Point(-text.width - 3, -3), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(150, 150, 150), 1, cv::LINE_AA);  // inside the ring, right of the centre
    }
  }
  for (int pass = 0; pass < 2; ++pass) {  // rejected first, used on top
    for (std::size_t i = 0; i < views.size(); ++i) {
      if (result.views[i].used != (pass == 1)) continue;
      const cv::Scalar colour = pass == 1 ? cv::Scalar(80, 220, 80) : cv::Scalar(60, 60, 230);
      for (const cv::Point2f& p : views[i].corners) cv::circle(picture, pixelPoint(p.x, p.y), 2, colour, cv::FILLED, cv::LINE_AA);
    }
  }
  char caption[160];
  std::snprintf(caption, sizeof caption, "%d views used, %d rejected, rms %.3f px, corners up to %.1f deg",
                result.viewsUsed(), result.viewsRejected(), result.rms_px, maxCornerAngleDeg(result, views));
  cv::putText(picture, caption, cv::Point(8, static_cast<int>(c.height) - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  return picture;
}

double maxCornerAngleDeg(const CalibrationResult& result, const std::vector<View>& views) {
  const vpCameraParameters camera = vine::visp::kannalaBrandtParameters(result.camera);
  double largest = 0.0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (!result.views[i].used) continue;
    for (const cv::Point2f& p : views[i].corners) {
      double x = 0.0, y = 0.0;
      vpPixelMeterConversion::convertPoint(camera, p.x, p.y, x, y);
      largest = std::max(largest, std::atan(std::hypot(x, y)) / kDeg);
    }
  }
  return largest;
}

cv::Matx33d undistortedPinhole(const KannalaBrandtCamera& c, double hfov_deg) {
  const double f = 0.5 * c.width / std::tan(0.5 * hfov_deg * kDeg);
  return cv::Matx33d(f, 0, 0.5 * (c.width - 1.0), 0, f, 0.5 * (c.height - 1.0), 0, 0, 1);
}

cv::Mat undistortView(const cv::Mat& image, const KannalaBrandtCamera& c, double hfov_deg) {
  const OpenCvFisheye f = toOpenCv(c);
  cv::Mat map1, map2, out;
  cv::fisheye::initUndistortRectifyMap(f.K, f.D, cv::Matx33d::eye(), undistortedPinhole(c, hfov_deg), image.size(),
                                       CV_32FC1, map1, map2);
  cv::remap(image, out, map1, map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

double straightnessRmsPx(const View& view, const BoardSize& board, double square_m, const KannalaBrandtCamera& c,
                         double hfov_deg) {
  const OpenCvFisheye f = toOpenCv(c);
  std::vector<cv::Point2d> undistorted;
  cv::fisheye::undistortPoints(toDouble(view.corners), undistorted, f.K, f.D, cv::noArray(), undistortedPinhole(c, hfov_deg));
  std::vector<cv::Point2d> plane;
  for (const cv::Point3d& p : boardPoints(board, square_m)) plane.emplace_back(p.x, p.y);
  const cv::Mat H = cv::findHomography(plane, undistorted, 0);
  std::vector<cv::Point2d> mapped;
  cv::perspectiveTransform(plane, mapped, H);
  double sum_sq = 0.0;
  for (std::size_t k = 0; k < mapped.size(); ++k) sum_sq += (mapped[k] - undistorted[k]).dot(mapped[k] - undistorted[k]);
  return std::sqrt(sum_sq / mapped.size());
}

}  // namespace vine::camcal
