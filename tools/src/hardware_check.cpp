#include "vine/tools/hardware_check.hpp"

#include <opencv2/videoio.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <thread>

#include "vine/nodes/imu_node.hpp"
#include "vine/nodes/serial_valve_backend.hpp"

namespace vine::tools {
namespace {

using Clock = std::chrono::steady_clock;
const char* const kValveNames[4] = {"sPAM 1", "sPAM 2", "sPAM 3", "main tube"};

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

double reading(const nodes::PressureReading& r, int k) { return k < 3 ? r.spam_kpa[k] : r.main_tube_kpa; }

// The valve board driven in real time at 500 Hz.
class BoardSession {
 public:
  explicit BoardSession(const io::SerialConfig& serial) : backend_(serial.device, serial.baud, 500.0) {}

  /// Writes `drive` every 2 ms for up to `seconds`, until `done(reading)` says so.
  bool run(double seconds, const nodes::ValveDrive& drive,
           const std::function<bool(const nodes::PressureReading&)>& done = {}) {
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < end) {
      const std::int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch()).count();
      backend_.poll(now);
      backend_.write(drive, now);
      if (backend_.latestReading() && backend_.latestReading()->utime != last_reading_utime_) {
        last_reading_utime_ = backend_.latestReading()->utime;
        ++readings_;
        if (done && done(*backend_.latestReading())) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }
  std::optional<nodes::PressureReading> latest() const { return backend_.latestReading(); }
  nodes::SerialValveBackend& backend() { return backend_; }
  int readings() const { return readings_; }

 private:
  nodes::SerialValveBackend backend_;
  std::int64_t last_reading_utime_ = -1;
  int readings_ = 0;
};

nodes::ValveDrive ventAll() { return {{-1.0, -1.0, -1.0}, -1.0}; }

void checkValve(BoardSession& board, int k, const HardwareCheckOptions& o, std::vector<CheckItem>& items) {
  const RobotLimits& lim = o.valves.controller.limits;
  const double limit = k < 3 ? lim.max_pressure_kpa : lim.main_tube_max_kpa;
  const double step = std::min(o.step_kpa, 0.5 * limit);  // never near the limit
  const std::string name = std::string("valve ") + kValveNames[k];
  board.run(2.0, ventAll(), [](const nodes::PressureReading& r) {
    return std::max({r.spam_kpa[0], r.spam_kpa[1], r.spam_kpa[2], r.main_tube_kpa}) < 0.2;
  });
  const nodes::PressureReading before = *board.latest();
  nodes::ValveDrive fill{};
  (k < 3 ? fill.spam[k] : fill.main_tube) = 0.5;
  const auto t0 = Clock::now();
  const bool answered = board.run(o.response_timeout_s, fill, [&](const nodes::PressureReading& r) {
    for (int j = 0; j < 4; ++j) {
      if (reading(r, j) - reading(before, j) >= step || reading(r, j) >= 0.5 * limit) return true;
    }
    return false;
  });
  const double fill_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const nodes::PressureReading after = *board.latest();
  int moved = -1;
  for (int j = 0; j < 4; ++j) {
    if (j != k && reading(after, j) - reading(before, j) > o.crosstalk_threshold_kpa) moved = j;
  }
  const double own_rise = reading(after, k) - reading(before, k);
  if (!answered || own_rise < 0.5 * step) {
    items.push_back({"FAIL", name, moved >= 0 ? std::string("its sensor did not answer; sensor of ") + kValveNames[moved] +
                                                    " did (swapped sensor or tubing)"
                                              : format("no response within %.1f s (dead valve or sensor)", o.response_timeout_s)});
    return;
  }
  if (moved >= 0) {
    items.push_back({"FAIL", name, std::string("crosstalk: the sensor of ") + kValveNames[moved] + " rose too"});
    return;
  }
  items.push_back({"PASS", name, format("+%.2f kPa in %.2f s, own sensor only", own_rise, fill_s)});
  // Leak: valve closed, pressure decay over the window.
  const double p_start = reading(after, k);
  board.run(o.leak_window_s, nodes::ValveDrive{});
  const double decay = (p_start - reading(*board.latest(), k)) / o.leak_window_s;
  items.push_back({decay > o.leak_threshold_kpa_per_s ? "FAIL" : "PASS", std::string("leak ") + kValveNames[k],
                   format("%.3f kPa/s with the valve closed (limit %.3f)", decay, o.leak_threshold_kpa_per_s)});
}

void checkBoard(const HardwareCheckOptions& o, std::vector<CheckItem>& items) {
  BoardSession board(o.valves.serial);
  board.run(1.0, ventAll());
  const double rate_hz = static_cast<double>(board.backend().readingsReceived()) / 1.0;
  if (rate_hz < 100.0) {
    items.push_back({"FAIL", "pressure sensors", format("%.0f readings in 1 s from the board (need 100)", rate_hz) +
                                                     " on " + o.valves.serial.device});
    return;
  }
  items.push_back({"PASS", "pressure sensors", format("readings at %.0f Hz", rate_hz)});
  board.backend().requestZero();
  const bool zeroed = board.run(1.0, ventAll(), [&](const nodes::PressureReading&) { return board.backend().zeroAcknowledged(); });
  items.push_back({zeroed ? "PASS" : "FAIL", "sensor zero", zeroed ? "zeroed at ambient" : "the board did not acknowledge the zero request (a chamber not at ambient?)"});
  for (int k = 0; k < 4; ++k) checkValve(board, k, o, items);
  board.run(1.0, ventAll());
}

void checkImu(const HardwareCheckOptions& o, std::vector<CheckItem>& items) {
  nodes::Bno055Source source(o.imu.serial.device, o.imu.serial.baud);
  int samples = 0;
  std::optional<nodes::ImuReading> last;
  const auto start = Clock::now();
  std::optional<Clock::time_point> first_sample;
  while (Clock::now() - start < std::chrono::seconds(3)) {
    const std::int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch()).count();
    if (auto r = source.poll(now)) {
      if (!first_sample) first_sample = Clock::now();
      ++samples;
      last = r;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  if (!last) {
    items.push_back({"FAIL", "IMU", "no data from the BNO055 on " + o.imu.serial.device});
    return;
  }
  const double rate = samples / std::max(1e-3, std::chrono::duration<double>(Clock::now() - *first_sample).count());
  items.push_back({rate >= 90.0 ? "PASS" : "FAIL", "IMU rate", format("%.0f samples/s (need 90)", rate)});
  const double g = last->gravity_imu_mps2.norm();
  items.push_back({std::abs(g - 9.81) < 0.5 ? "PASS" : "FAIL", "IMU gravity", format("|g| = %.2f m/s^2", g)});
  char calib[120];
  std::snprintf(calib, sizeof calib, "system %d, gyro %d, accel %d, mag %d (3 = calibrated)", last->calibration_system,
                last->calibration_gyro, last->calibration_accel, last->calibration_mag);
  items.push_back({last->calibration_system == 3 ? "PASS" : "FAIL", "IMU calibration", calib});
}

void checkCamera(const HardwareCheckOptions& o, std::vector<CheckItem>& items) {
  if (o.camera_device.empty()) {
    items.push_back({"SKIP", "camera", "no --camera given"});
    return;
  }
  cv::VideoCapture capture(o.camera_device, cv::CAP_V4L2);
  if (!capture.isOpened()) {
    items.push_back({"FAIL", "camera", "cannot open " + o.camera_device});
    return;
  }
  cv::Mat frame;
  int frames = 0;
  const auto start = Clock::now();
  while (Clock::now() - start < std::chrono::seconds(2) && capture.read(frame)) ++frames;
  const double fps = frames / std::chrono::duration<double>(Clock::now() - start).count();
  items.push_back({fps >= 25.0 ? "PASS" : "FAIL", "camera", format("%.1f frames/s, %.0f x %.0f", fps, frame.cols, frame.rows)});
}

}  // namespace

std::vector<CheckItem> runHardwareCheck(const HardwareCheckOptions& o) {
  std::vector<CheckItem> items;
  checkBoard(o, items);
  if (o.check_imu) {
    checkImu(o, items);
  } else {
    items.push_back({"SKIP", "IMU", "--no-imu"});
  }
  checkCamera(o, items);
  return items;
}

}  // namespace vine::tools
