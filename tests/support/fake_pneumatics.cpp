#include "support/fake_pneumatics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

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

FakeValveBoard::FakeValveBoard() {
  const vb_hal hal{this, &FakeValveBoard::readSensor, &FakeValveBoard::setValves, &FakeValveBoard::writeUart};
  vb_init(&board_, &hal);
}

// The MPX5100DP's transfer function, Vout / Vs = 0.009 P + 0.04, quantised as the board's
// 16-sample sum of 10-bit conversions.
std::uint16_t FakeValveBoard::readSensor(void* self, std::uint8_t channel) {
  const double ratio = 0.009 * static_cast<FakeValveBoard*>(self)->plant.sensorReading(channel) + 0.04;
  return static_cast<std::uint16_t>(std::clamp(std::lround(ratio * VB_ADC_FULL_SCALE), 0L, long{VB_ADC_FULL_SCALE}));
}

void FakeValveBoard::setValves(void* self, std::uint8_t channel, std::uint16_t fill, std::uint16_t vent) {
  auto* board = static_cast<FakeValveBoard*>(self);
  const double u = (static_cast<double>(fill) - static_cast<double>(vent)) / VB_DRIVE_FULL_SCALE;
  (channel < 3 ? board->last_drive.spam[channel] : board->last_drive.main_tube) = u;
}

void FakeValveBoard::writeUart(void* self, const std::uint8_t* data, std::uint8_t size) {
  auto* board = static_cast<FakeValveBoard*>(self);
  board->tx_pending_.insert(board->tx_pending_.end(), data, data + size);
}

void FakeValveBoard::startRealTime() {
  running_ = true;
  thread_ = std::thread([this] {
    const auto start = std::chrono::steady_clock::now();
    auto next = start, previous = start;
    while (running_) {
      next += std::chrono::milliseconds(2);
      std::this_thread::sleep_until(next);
      // The time that really passed (a loaded machine wakes the thread late): the plant and the
      // line move with it.
      const auto now = std::chrono::steady_clock::now();
      const double dt_s = std::min(0.05, std::chrono::duration<double>(now - previous).count());
      previous = now;
      step(dt_s, std::chrono::duration<double, std::milli>(now - start).count());
    }
  });
}

void FakeValveBoard::stopRealTime() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void FakeValveBoard::step(double dt_s, double board_time_ms) {
  const auto now_ms = static_cast<std::uint16_t>(static_cast<std::int64_t>(board_time_ms) & 0xFFFF);
  const double bytes_per_s = line_baud / static_cast<double>(10);  // 8N1
  std::size_t rx_budget = 1 << 20, tx_budget = 1 << 20;
  if (line_baud > 0) {  // the credit of a UART that carries bytes_per_s; at most 20 ms of line time banked
    const double bank = std::max(2.0 * bytes_per_s * dt_s, 0.02 * bytes_per_s) + 1.0;
    rx_credit_bytes_ = std::min(rx_credit_bytes_ + bytes_per_s * dt_s, bank);
    tx_credit_bytes_ = std::min(tx_credit_bytes_ + bytes_per_s * dt_s, bank);
    rx_budget = static_cast<std::size_t>(rx_credit_bytes_);
    tx_budget = static_cast<std::size_t>(tx_credit_bytes_);
  }
  if (!stop_reading) {
    const std::vector<std::uint8_t> bytes = pty_.readAvailable(rx_budget);
    rx_credit_bytes_ -= static_cast<double>(bytes.size());
    bytes_received_ += static_cast<std::int64_t>(bytes.size());
    for (std::uint8_t b : bytes) vb_receive(&board_, b, now_ms);
  }
  vb_tick(&board_, now_ms);
  // What the UART sends this step; the rest waits in its transmit buffer.
  const std::size_t n = std::min(tx_budget, tx_pending_.size());
  if (n > 0) {
    pty_.write(tx_pending_.data(), n);
    tx_pending_.erase(tx_pending_.begin(), tx_pending_.begin() + static_cast<std::ptrdiff_t>(n));
    tx_credit_bytes_ -= static_cast<double>(n);
    bytes_sent_ += static_cast<std::int64_t>(n);
  }
  plant.step(last_drive, dt_s);
}

}  // namespace vine::testing
