#pragma once
// The generator's random draws (private to vine::experiments): one stream per (sweep seed,
// index, purpose), so that scenario 17 of seed 1 is the same whatever the sweep's count, and
// the family's draws (scenario_family.hpp) never shift the generator's.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "vine/random.hpp"

namespace vine::experiments {

/// The purposes of a scenario's streams.
enum class DrawStream : std::uint64_t { kGenerator = 0, kFamily = 1 };

/// splitmix64's finaliser: one well-mixed 64-bit value per (sweep seed, index), so that
/// scenario streams of neighbouring indices are unrelated.
inline std::uint64_t mixBits(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class Draw {
 public:
  Draw(std::uint64_t sweep_seed, int index, DrawStream purpose = DrawStream::kGenerator)
      : stream_(mixBits(mixBits(sweep_seed) + 0x9e3779b97f4a7c15ULL * (static_cast<std::uint64_t>(index) + 1)) ^
                mixBits(static_cast<std::uint64_t>(purpose) * 0xd1b54a32d192ed03ULL)) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * stream_.uniform(); }
  template <typename Range>
  double uniformIn(const Range& r) { return uniform(r[0], r[1]); }
  /// exp(U(log lo, log hi)): a factor drawn evenly on a log scale (lo, hi > 0).
  template <typename Range>
  double logUniformIn(const Range& r) { return std::exp(uniform(std::log(r[0]), std::log(r[1]))); }
  double spread(double s) { return uniform(1.0 - s, 1.0 + s); }
  bool chance(double probability) { return stream_.uniform() < probability; }
  int integer(int lo, int hi) {  // in [lo, hi]
    return std::min(hi, lo + static_cast<int>(std::floor(stream_.uniform() * (hi - lo + 1))));
  }
  std::uint64_t raw() { return stream_.nextU64(); }

 private:
  vine::RandomStream stream_;
};

}  // namespace vine::experiments
