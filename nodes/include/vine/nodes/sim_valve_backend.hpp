#pragma once
// Valve backend for simulation: valve drives out on VINE_VALVE_OUTPUT, sensor pressures in
// on VINE_SENSOR_PRESSURES, exactly as a board would send them.
#include "vine/bus/typed_channel.hpp"
#include "vine/nodes/valve_backend.hpp"

namespace vine::nodes {

class SimValveBackend final : public ValveBackend {
 public:
  explicit SimValveBackend(bus::MessageBus& bus);
  void poll(std::int64_t now_us) override;
  std::optional<PressureReading> latestReading() const override { return latest_; }
  void write(const ValveDrive& drive, std::int64_t now_us) override;
  std::int64_t droppedReadings() const override { return readings_.counters().dropped(); }

 private:
  bus::MessageBus& bus_;
  std::optional<vine_lcm::sensor_pressures_t> unstamped_;
  std::optional<PressureReading> latest_;
  std::int64_t sequence_ = 0;
  bus::Subscription<vine_lcm::sensor_pressures_t> readings_;
};

}  // namespace vine::nodes
