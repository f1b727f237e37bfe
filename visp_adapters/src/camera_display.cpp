#include "vine/visp/camera_display.hpp"

#include <visp3/core/vpDisplay.h>
#include <visp3/core/vpException.h>
#include <visp3/gui/vpDisplayX.h>

#include <cstdlib>
#include <stdexcept>

namespace vine::visp {
namespace {

vpImagePoint at(const Eigen::Vector2d& uv) { return vpImagePoint(uv.y(), uv.x()); }  // (i = v, j = u)

}  // namespace

OperatorKey parseOperatorKey(const std::string& key) {
  if (key == "w") return OperatorKey::kUp;
  if (key == "s") return OperatorKey::kDown;
  if (key == "a") return OperatorKey::kLeft;
  if (key == "d") return OperatorKey::kRight;
  if (key == " ") return OperatorKey::kPause;
  if (key == "m") return OperatorKey::kManual;
  if (key == "c") return OperatorKey::kRecalibrate;
  if (key == "q") return OperatorKey::kQuit;
  return OperatorKey::kNone;
}

CameraDisplay::CameraDisplay(std::string title) : title_(std::move(title)) {}

CameraDisplay::~CameraDisplay() = default;

void CameraDisplay::show(const vpImage<unsigned char>& image, const DisplayOverlay& overlay) {
  const bool resized = frame_.getWidth() != image.getWidth() || frame_.getHeight() != image.getHeight();
  if (resized) display_.reset();
  frame_.resize(image.getHeight(), image.getWidth(), false);
  std::copy(image.bitmap, image.bitmap + image.getSize(), frame_.bitmap);
  if (!display_) {
    if (std::getenv("DISPLAY") == nullptr) throw std::runtime_error("--display: no X display ($DISPLAY is not set)");
    try {
      auto display = std::make_unique<vpDisplayX>();
      display->init(frame_, -1, -1, title_);
      display_ = std::move(display);
    } catch (const vpException& e) {
      throw std::runtime_error("--display: cannot open an X window: " + e.getStringMessage());
    }
  }
  vpDisplay::display(frame_);
  if (overlay.target_uv_px) vpDisplay::displayCross(frame_, at(*overlay.target_uv_px), 21, vpColor::blue, 2);
  if (overlay.feature_uv_px) {
    vpDisplay::displayCross(frame_, at(*overlay.feature_uv_px), 15, overlay.feature_valid ? vpColor::green : vpColor::red, 2);
  }
  for (std::size_t k = 0; k < overlay.lines.size(); ++k) {
    vpDisplay::displayText(frame_, static_cast<int>(15 + 15 * k), 10, overlay.lines[k], vpColor::yellow);
  }
  vpDisplay::flush(frame_);
}

std::optional<Eigen::Vector2d> CameraDisplay::click() {
  if (!display_) return std::nullopt;
  vpImagePoint ip;
  vpMouseButton::vpMouseButtonType button = vpMouseButton::button1;
  if (!vpDisplay::getClick(frame_, ip, button, false) || button != vpMouseButton::button1) return std::nullopt;
  return Eigen::Vector2d(ip.get_u(), ip.get_v());
}

OperatorKey CameraDisplay::key() {
  if (!display_) return OperatorKey::kNone;
  key_.clear();
  if (!vpDisplay::getKeyboardEvent(frame_, key_, false)) return OperatorKey::kNone;
  return parseOperatorKey(key_);
}

void CameraDisplay::capture(vpImage<vpRGBa>& out) {
  if (display_) vpDisplay::getImage(frame_, out);
}

}  // namespace vine::visp
