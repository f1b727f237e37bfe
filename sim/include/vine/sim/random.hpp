#pragma once
// Seeded random streams, one per sensor (pressure sensors, IMU, camera, spin), so that adding
// a draw to one sensor never changes another's noise: vine::RandomStream (vine/random.hpp:
// xoshiro256** and a Box-Muller normal, the same numbers on every platform and standard
// library, unlike std::normal_distribution, whose algorithm is implementation-defined).
#include <cstdint>

#include "vine/random.hpp"

namespace vine::sim {

/// Which sensor a stream belongs to; mixed with the scenario seed.
enum class StreamId : std::uint64_t {
  kPressureSensors = 1,
  kImuNoise = 2,
  kImuBias = 3,
  kCamera = 4,
  kSpin = 5,
};

class RandomStream : public vine::RandomStream {
 public:
  using vine::RandomStream::RandomStream;
  RandomStream(std::uint64_t scenario_seed, StreamId stream)
      : vine::RandomStream(scenario_seed, static_cast<std::uint64_t>(stream)) {}
};

}  // namespace vine::sim
