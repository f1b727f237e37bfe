#include "support/fake_pneumatics.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "vine/nodes/serial_valve_backend.hpp"

namespace vine::testing {

void FakePneumatics::step(const nodes::ValveDrive& drive, double dt_s) {
  for (int k = 0; k < 4; ++k) {
    const double u = k == dead_valve ? 0.0 : std::clamp(k < 3 ? drive.spam[k] : drive.main_tube, -1.0, 1.0);
    double& p = pressure_kpa[k];
    p += dt_s * (u > 0 ? u * rate_per_s * (supply_kpa - p) : u * rate_per_s * p);
    p -= dt_s * leak_per_s[k] * p;
  }
}

double FakePneumatics::sensorReading(int channel) const {
  if (channel == swapped_sensors[0]) return pressure_kpa[swapped_sensors[1]];
  if (channel == swapped_sensors[1]) return pressure_kpa[swapped_sensors[0]];
  return pressure_kpa[channel];
}

void FakeValveBoard::startRealTime() {
  running_ = true;
  thread_ = std::thread([this] {
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    while (running_) {
      next += std::chrono::milliseconds(2);
      std::this_thread::sleep_until(next);
      step(0.002, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    }
  });
}

void FakeValveBoard::stopRealTime() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void FakeValveBoard::step(double dt_s, double board_time_ms) {
  std::vector<std::string> lines;
  const std::vector<std::uint8_t> bytes = pty_.readAvailable();
  splitter_.feed(bytes.data(), bytes.size(), lines);
  std::string body;
  for (const std::string& line : lines) {
    double s[4];
    if (!nodes::verifyChecksummed(line, body)) {
      ++bad_lines;
    } else if (body == "Z") {
      ++zero_requests;
      writeRaw(nodes::withChecksum("OK,Z"));
    } else if (std::sscanf(body.c_str(), "V,%lf,%lf,%lf,%lf", &s[0], &s[1], &s[2], &s[3]) == 4) {
      last_drive = nodes::ValveDrive{{s[0], s[1], s[2]}, s[3]};
      ++valve_lines;
    } else {
      ++bad_lines;
    }
  }
  // Like the firmware: report only while the host talks (a valid line within 100 ms), so
  // nothing piles up in the buffer before the host opens the port.
  steps_since_host_line_ = lines.empty() ? steps_since_host_line_ + 1 : 0;
  plant.step(last_drive, dt_s);
  if (steps_since_host_line_ * dt_s > 0.1) return;
  char body_out[128];
  std::snprintf(body_out, sizeof body_out, "P,%.0f,%.4f,%.4f,%.4f,%.4f", board_time_ms, plant.sensorReading(0),
                plant.sensorReading(1), plant.sensorReading(2), plant.sensorReading(3));
  writeRaw(nodes::withChecksum(body_out));
}

}  // namespace vine::testing
