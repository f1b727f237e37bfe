#include "support/fake_pneumatics.hpp"

#include <algorithm>
#include <cstdio>

#include "vine/nodes/serial_valve_backend.hpp"

namespace vine::testing {

void FakePneumatics::step(const nodes::ValveDrive& drive, double dt_s) {
  for (int k = 0; k < 4; ++k) {
    const double u = std::clamp(k < 3 ? drive.spam[k] : drive.main_tube, -1.0, 1.0);
    double& p = pressure_kpa[k];
    p += dt_s * (u > 0 ? u * rate_per_s * (supply_kpa - p) : u * rate_per_s * p);
  }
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
  plant.step(last_drive, dt_s);
  char body_out[128];
  std::snprintf(body_out, sizeof body_out, "P,%.0f,%.4f,%.4f,%.4f,%.4f", board_time_ms,
                plant.pressure_kpa[0], plant.pressure_kpa[1], plant.pressure_kpa[2], plant.pressure_kpa[3]);
  writeRaw(nodes::withChecksum(body_out));
}

}  // namespace vine::testing
