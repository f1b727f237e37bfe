// `vine camera capture`'s live loop (camera_commands.hpp).
#include <visp3/core/vpDisplay.h>
#include <visp3/core/vpImage.h>
#include <visp3/gui/vpDisplayX.h>
#include <visp3/sensor/vpV4l2Grabber.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "vine/camera_calibration/camera_commands.hpp"
#include "vine/demand.hpp"

namespace vine::camcal {

namespace fs = std::filesystem;

nlohmann::json captureChessboardViews(const ChessboardCaptureOptions& o) {
  const BoardSize board = parseBoardSize(o.board, "--board");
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
    const std::vector<cv::Point2f> corners = findChessboard(grey, board);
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
  return {{"device", o.device}, {"kept", kept}, {"images", o.images}};
}

}  // namespace vine::camcal
