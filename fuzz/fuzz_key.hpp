#pragma once
// The key and clock of the authenticated-bus target and its signed seeds. Not a secret: the
// key exists only here, so that seeds made by vine_fuzz_seeds verify inside the target.
#include <array>
#include <cstdint>

#include "vine/bus/authentication.hpp"

namespace vine::fuzz {

/// The receiver's (and the seeds' sender's) fixed clock [us since the epoch].
inline constexpr std::int64_t kSeedClockUtime = 1'800'000'000'000'000;
/// The sender id the seeds carry (the receiver's is another).
inline constexpr std::uint64_t kSeedSenderId = 3;
std::array<std::uint8_t, bus::BusKey::kBytes> fuzzKeyBytes();

}  // namespace vine::fuzz
