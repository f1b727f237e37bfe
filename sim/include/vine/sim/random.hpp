#pragma once
// Seeded random streams, one per sensor (pressure sensors, IMU, camera, spin), so that adding
// a draw to one sensor never changes another's noise. xoshiro256** seeded through splitmix64
// and a Box-Muller normal: the same numbers on every platform and standard library (unlike
// std::normal_distribution, whose algorithm is implementation-defined).
#include <cstdint>

namespace vine::sim {

/// Which sensor a stream belongs to; mixed with the scenario seed.
enum class StreamId : std::uint64_t {
  kPressureSensors = 1,
  kImuNoise = 2,
  kImuBias = 3,
  kCamera = 4,
  kSpin = 5,
};

class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed = 0);
  RandomStream(std::uint64_t scenario_seed, StreamId stream);

  std::uint64_t nextU64();
  /// Uniform on [0, 1) with 53 random bits.
  double uniform();
  /// Standard normal N(0, 1).
  double normal();

 private:
  std::uint64_t s_[4];
  double spare_normal_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace vine::sim
