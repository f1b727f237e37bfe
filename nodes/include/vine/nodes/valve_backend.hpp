#pragma once
// Where the valve controller's outputs go and its pressure readings come from: the
// simulator over the bus (SimValveBackend) or a microcontroller board on a serial line
// (SerialValveBackend, docs/valve_board_protocol.md).
#include <array>
#include <cstdint>
#include <optional>

namespace vine::nodes {

struct PressureReading {
  std::int64_t utime = 0;                  // when the reading arrived [us]
  std::array<double, 3> spam_kpa{};        // gauge pressures [kPa]
  double main_tube_kpa = 0.0;
};

/// Valve drive per valve in [-1, 1]: > 0 fills from the supply, < 0 vents, 0 closed.
struct ValveDrive {
  std::array<double, 3> spam{};
  double main_tube = 0.0;
};

class ValveBackend {
 public:
  virtual ~ValveBackend() = default;
  /// Reads whatever arrived (non-blocking); `now_us` stamps new readings.
  virtual void poll(std::int64_t now_us) = 0;
  virtual std::optional<PressureReading> latestReading() const = 0;
  virtual void write(const ValveDrive& drive, std::int64_t now_us) = 0;
  /// Readings dropped as malformed (bad checksum, bad numbers, wrong type on the bus).
  virtual std::int64_t droppedReadings() const = 0;
  /// The link to the valves stopped taking output (a serial board whose reader stopped):
  /// the controller reports pressure_state_t::FAULT_LINK_STALLED and vents.
  virtual bool linkStalled() const { return false; }
};

}  // namespace vine::nodes
