#pragma once
// The processes' window on the tip camera (vpDisplayX): the frame, the tracked feature
// (green cross; red when lost), the desired feature s* (blue cross), lines of text (errors,
// pressures, state); clicks and key presses read without blocking. The window opens on the
// first frame and keeps its own copy of the image (vpDisplay binds to one image), so showing
// a frame of the same size allocates nothing. Needs an X server ($DISPLAY; Xvfb in tests).
//
// Keys: ViSP's X display reports printable keys only (no arrow keys), so the nudges are
// w/a/s/d (up/left/down/right); space pauses or resumes, m toggles manual, c recalibrates,
// q quits. parseOperatorKey() maps them, so that the mapping is testable without X.
#include <visp3/core/vpImage.h>
#include <visp3/core/vpRGBa.h>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

class vpDisplay;

namespace vine::visp {

struct DisplayOverlay {
  std::optional<Eigen::Vector2d> feature_uv_px;  // the tracker's estimate
  bool feature_valid = false;
  std::optional<Eigen::Vector2d> target_uv_px;   // s* (the servo's desired feature)
  std::vector<std::string> lines;                // text, top left, one per line
};

enum class OperatorKey { kNone, kUp, kDown, kLeft, kRight, kPause, kManual, kRecalibrate, kQuit };

/// A key as vpDisplay::getKeyboardEvent reports it (e.g. "w", " ", "m").
OperatorKey parseOperatorKey(const std::string& key);

class CameraDisplay {
 public:
  explicit CameraDisplay(std::string title);
  ~CameraDisplay();
  CameraDisplay(const CameraDisplay&) = delete;
  CameraDisplay& operator=(const CameraDisplay&) = delete;

  /// Draws `image` with the overlay and flushes; opens the window on the first call
  /// (throws std::runtime_error when there is no X display).
  void show(const vpImage<unsigned char>& image, const DisplayOverlay& overlay);
  /// A left click since the last call, in pixels (u, v).
  std::optional<Eigen::Vector2d> click();
  OperatorKey key();
  bool opened() const { return display_ != nullptr; }
  /// What the window shows now, overlay included (vpDisplay::getImage).
  void capture(vpImage<vpRGBa>& out);

 private:
  std::string title_;
  vpImage<unsigned char> frame_;
  std::unique_ptr<vpDisplay> display_;
  std::string key_;
};

}  // namespace vine::visp
