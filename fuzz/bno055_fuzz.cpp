// The BNO055 UART protocol (nodes/bno055.hpp) on any bytes from the chip, fed in chunks as
// a serial port delivers them, with requests polled between chunks. A reading it returns is
// finite and its quaternion unit. Input: chunks, each a length byte then the bytes.
// Seeds: the chip's answers and data bursts (corpus/bno055).
#include <cmath>

#include "fuzz_target.hpp"
#include "vine/nodes/bno055.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vine::nodes::Bno055Protocol protocol;
  std::int64_t now_us = 0;
  for (std::size_t at = 0; at < size;) {
    const std::size_t chunk = std::min<std::size_t>(data[at], size - at - 1);
    ++at;
    static_cast<void>(protocol.nextRequest(now_us));
    if (const auto reading = protocol.feed(data + at, chunk, now_us)) {
      if (!reading->gravity_imu_mps2.allFinite() || !reading->orientation.coeffs().allFinite() ||
          std::abs(reading->orientation.norm() - 1.0) > 1e-6)
        __builtin_trap();
    }
    at += chunk;
    now_us += 10'000;
  }
  return 0;
}
