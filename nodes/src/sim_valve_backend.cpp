#include "vine/nodes/sim_valve_backend.hpp"

namespace vine::nodes {

SimValveBackend::SimValveBackend(bus::MessageBus& bus)
    : bus_(bus),
      readings_(bus, bus::channels::kSensorPressures,
                [this](const vine_lcm::sensor_pressures_t& m) { unstamped_ = m; }) {}

void SimValveBackend::poll(std::int64_t now_us) {
  if (!unstamped_) return;
  PressureReading reading;
  reading.utime = now_us;  // arrival time: staleness is judged on the receiver's clock
  for (int i = 0; i < 3; ++i) reading.spam_kpa[i] = unstamped_->spam_pressure_kpa[i];
  reading.main_tube_kpa = unstamped_->main_tube_pressure_kpa;
  latest_ = reading;
  unstamped_.reset();
}

void SimValveBackend::write(const ValveDrive& drive, std::int64_t now_us) {
  vine_lcm::valve_output_t m;
  m.utime = now_us;
  m.sequence = ++sequence_;
  for (int i = 0; i < 3; ++i) m.spam_valve[i] = drive.spam[i];
  m.main_tube_valve = drive.main_tube;
  bus::publish(bus_, bus::channels::kValveOutput, m);
}

}  // namespace vine::nodes
