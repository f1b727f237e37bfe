#pragma once
// The project's random numbers: the same on every platform and standard library, unlike
// std::uniform_real_distribution and std::normal_distribution, whose algorithms are
// implementation-defined (a seed would give other samples, noise and figures elsewhere).
//   RandomStream   xoshiro256** seeded through splitmix64, a 53-bit uniform and a
//                  Box-Muller normal; independent streams from one seed (the simulator's
//                  sensors: vine/sim/random.hpp), the workspace sweep.
//   unitInterval, boxMuller: the two conversions, shared with the generators that keep
//                  std::mt19937_64's bits (fixed by the standard) because shipped data come
//                  from them (SyntheticRandom: data/calibration/; bus::LossyBus).
#include <cstdint>
#include <utility>

namespace vine {

/// Uniform on [0, 1) from the top 53 bits of a 64-bit draw.
inline double unitInterval(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

/// Box-Muller: two independent standard normals (radius * cos, radius * sin) from
/// u1 in (0, 1] (never log(0)) and u2 in [0, 1).
std::pair<double, double> boxMuller(double u1, double u2);

class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed = 0);
  /// Stream `stream` of `seed`: streams of one seed are independent of each other.
  RandomStream(std::uint64_t seed, std::uint64_t stream);

  std::uint64_t nextU64();
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return unitInterval(nextU64()); }
  /// Uniform on [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Standard normal N(0, 1) (Box-Muller; the second of each pair is kept for the next call).
  double normal();

 private:
  std::uint64_t s_[4];
  double spare_normal_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace vine
