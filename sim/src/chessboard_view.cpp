#include "vine/sim/chessboard_view.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "vine/demand.hpp"

namespace vine::sim {
namespace {

constexpr int kBackground = -1;

/// One number per convex region of the board plane: a square (margin cells included, split
/// along the square grid so that every region is convex), or the background.
struct BoardRegions {
  double square_m, x_min, x_max, y_min, y_max;
  int stride;

  explicit BoardRegions(const Chessboard& b)
      : square_m(b.square_m),
        x_min(-b.square_m - b.margin_m),
        x_max(b.inner_cols * b.square_m + b.margin_m),
        y_min(-b.square_m - b.margin_m),
        y_max(b.inner_rows * b.square_m + b.margin_m),
        stride(b.inner_cols + 4) {}

  int at(double x, double y) const {
    if (!(x >= x_min && x <= x_max && y >= y_min && y <= y_max)) return kBackground;
    const int a = static_cast<int>(std::floor(x / square_m)) + 2;  // margin cells: 0 and cols + 2
    const int b = static_cast<int>(std::floor(y / square_m)) + 2;
    return a + b * stride;
  }
};

}  // namespace

void Chessboard::validate() const {
  const auto fail = [](const std::string& key, const std::string& what) { throw InvalidInput(key + ": " + what); };
  if (inner_cols < 2 || inner_rows < 2) fail("board", "needs at least 2 x 2 inner corners");
  if (!(std::isfinite(square_m) && square_m > 0.0)) fail("square_m", "must be finite and > 0");
  if (!(std::isfinite(margin_m) && margin_m >= 0.0 && margin_m < square_m)) fail("margin_m", "must be in [0, square_m)");
  for (double r : {white, black, background}) {
    if (!(r >= 0.0 && r <= 1.0)) fail("reflectance", "must be in [0, 1]");
  }
}

Eigen::Vector3d Chessboard::corner_Board(int col, int row) const { return {col * square_m, row * square_m, 0.0}; }

std::vector<Eigen::Vector3d> Chessboard::outline_Board() const {
  const BoardRegions r(*this);
  return {{r.x_min, r.y_min, 0.0}, {r.x_max, r.y_min, 0.0}, {r.x_max, r.y_max, 0.0}, {r.x_min, r.y_max, 0.0}};
}

double Chessboard::reflectance(double x_m, double y_m) const {
  const BoardRegions regions(*this);
  if (regions.at(x_m, y_m) == kBackground) return background;
  const int a = static_cast<int>(std::floor(x_m / square_m));
  const int b = static_cast<int>(std::floor(y_m / square_m));
  const bool in_squares = a >= -1 && a <= inner_cols && b >= -1 && b <= inner_rows;
  return in_squares && (a + b) % 2 == 0 ? black : white;  // square (-1, -1) is black
}

ChessboardRenderer::ChessboardRenderer(const visp::FisheyeCamera& camera, int samples)
    : camera_(camera), samples_(samples) {
  if (samples < 1 || samples > 64) throw InvalidInput("samples: must be in 1..64");
  const int w = static_cast<int>(camera_.intrinsics().width), h = static_cast<int>(camera_.intrinsics().height);
  corner_rays_.resize(static_cast<std::size_t>(w + 1) * (h + 1));
  corner_valid_.resize(corner_rays_.size());
  for (int v = 0; v <= h; ++v) {
    for (int u = 0; u <= w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * (w + 1) + u;
      Eigen::Vector3d ray = Eigen::Vector3d::Zero();
      corner_valid_[i] = camera_.unproject(u - 0.5, v - 0.5, ray) ? 1 : 0;
      corner_rays_[i] = ray;
    }
  }
}

void ChessboardRenderer::render(const Chessboard& board, const Eigen::Matrix3d& R_CameraBoard,
                                const Eigen::Vector3d& p_CameraBoard_Camera, std::vector<std::uint8_t>& grey) const {
  board.validate();
  const int w = static_cast<int>(camera_.intrinsics().width), h = static_cast<int>(camera_.intrinsics().height);
  grey.assign(static_cast<std::size_t>(w) * h, 0);
  const BoardRegions regions(board);
  const Eigen::Vector3d n_Camera = R_CameraBoard.col(2);
  const double n_dot_p = n_Camera.dot(p_CameraBoard_Camera);
  const Eigen::Matrix3d R_BoardCamera = R_CameraBoard.transpose();
  // Board-plane point of a ray from the camera centre (the plane seen from either side).
  const auto hit = [&](const Eigen::Vector3d& ray, double& x, double& y) {
    const double along = n_Camera.dot(ray);
    const double t = std::abs(along) > 1e-12 ? n_dot_p / along : -1.0;
    if (!(t > 0.0)) return false;
    const Eigen::Vector3d q = R_BoardCamera * (t * ray - p_CameraBoard_Camera);
    x = q.x();
    y = q.y();
    return true;
  };
  const auto reflectanceOf = [&](const Eigen::Vector3d& ray) {
    double x = 0.0, y = 0.0;
    return hit(ray, x, y) ? board.reflectance(x, y) : board.background;
  };
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i[4] = {static_cast<std::size_t>(v) * (w + 1) + u, static_cast<std::size_t>(v) * (w + 1) + u + 1,
                                static_cast<std::size_t>(v + 1) * (w + 1) + u, static_cast<std::size_t>(v + 1) * (w + 1) + u + 1};
      if (!(corner_valid_[i[0]] && corner_valid_[i[1]] && corner_valid_[i[2]] && corner_valid_[i[3]])) continue;  // black
      int region[4];
      for (int c = 0; c < 4; ++c) {
        double x = 0.0, y = 0.0;
        region[c] = hit(corner_rays_[i[c]], x, y) ? regions.at(x, y) : kBackground;
      }
      double value = 0.0;
      if (region[0] == region[1] && region[0] == region[2] && region[0] == region[3]) {
        value = reflectanceOf(corner_rays_[i[0]]);
      } else {  // an edge crosses the pixel: mean over samples x samples interpolated rays
        for (int sy = 0; sy < samples_; ++sy) {
          const double fy = (sy + 0.5) / samples_;
          for (int sx = 0; sx < samples_; ++sx) {
            const double fx = (sx + 0.5) / samples_;
            const Eigen::Vector3d ray = (1 - fy) * ((1 - fx) * corner_rays_[i[0]] + fx * corner_rays_[i[1]]) +
                                        fy * ((1 - fx) * corner_rays_[i[2]] + fx * corner_rays_[i[3]]);
            value += reflectanceOf(ray);
          }
        }
        value /= samples_ * samples_;
      }
      grey[static_cast<std::size_t>(v) * w + u] = static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0, 1.0) * 255.0));
    }
  }
}

}  // namespace vine::sim
