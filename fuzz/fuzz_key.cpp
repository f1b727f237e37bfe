#include "fuzz_key.hpp"

namespace vine::fuzz {

std::array<std::uint8_t, bus::BusKey::kBytes> fuzzKeyBytes() {
  std::array<std::uint8_t, bus::BusKey::kBytes> bytes{};
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(0x5A ^ i);
  return bytes;
}

}  // namespace vine::fuzz
