#include "support/fake_bno055.hpp"

#include <chrono>
#include <cmath>

#include "vine/nodes/bno055.hpp"

namespace vine::testing {
namespace {

void putInt16(std::vector<std::uint8_t>& out, double value) {
  const auto v = static_cast<std::int16_t>(std::lround(value));
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>((static_cast<std::uint16_t>(v) >> 8) & 0xFF));
}

}  // namespace

void FakeBno055::step() {
  const std::vector<std::uint8_t> bytes = pty_.readAvailable();
  pending_.insert(pending_.end(), bytes.begin(), bytes.end());
  while (pending_.size() >= 4) {
    const bool write = pending_[1] == nodes::bno055::kWrite;
    const std::size_t size = write ? 4 + pending_[3] : 4;
    if (pending_.size() < size) return;
    answer(std::vector<std::uint8_t>(pending_.begin(), pending_.begin() + size));
    pending_.erase(pending_.begin(), pending_.begin() + size);
  }
}

void FakeBno055::startRealTime() {
  running_ = true;
  thread_ = std::thread([this] {
    while (running_) {
      step();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
}

void FakeBno055::stopRealTime() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void FakeBno055::answer(const std::vector<std::uint8_t>& request) {
  using namespace nodes::bno055;
  if (request[0] != kStart) return pty_.write(std::vector<std::uint8_t>{kStatusResponse, 0x06}.data(), 2);
  if (request[1] == kWrite) {
    if (request[2] == kOprModeRegister) mode = request[4];
    const std::uint8_t ack[] = {kStatusResponse, kWriteSuccess};
    return pty_.write(ack, 2);
  }
  std::vector<std::uint8_t> out = {kReadResponse, request[3]};
  if (request[2] == kChipIdRegister) {
    out.push_back(kChipId);
  } else if (request[2] == kQuaternionRegister && request[3] == kBurstLength) {
    for (double c : {orientation.w(), orientation.x(), orientation.y(), orientation.z()}) putInt16(out, c * kQuaternionLsb);
    for (int k = 0; k < 3; ++k) putInt16(out, 0.0);  // linear acceleration
    for (int k = 0; k < 3; ++k) putInt16(out, gravity_mps2[k] * kGravityLsbPerMps2);
    out.push_back(25);  // temperature
    out.push_back(calib_stat);
    if (corrupt_next_burst) {
      out[2 + 15] ^= 0x7F;  // gravity x high byte: the magnitude becomes implausible
      corrupt_next_burst = false;
    }
    ++bursts_sent;
  } else {
    out = {kStatusResponse, 0x07};  // BUS_OVER_RUN_ERROR stand-in
  }
  pty_.write(out.data(), out.size());
}

}  // namespace vine::testing
