#include "vine/random.hpp"

#include <cmath>

namespace vine {
namespace {

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

std::pair<double, double> boxMuller(double u1, double u2) {
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 6.283185307179586 * u2;  // 2 pi
  return {radius * std::cos(angle), radius * std::sin(angle)};
}

RandomStream::RandomStream(std::uint64_t seed) {
  std::uint64_t state = seed;
  for (std::uint64_t& word : s_) word = splitmix64(state);
}

RandomStream::RandomStream(std::uint64_t seed, std::uint64_t stream)
    : RandomStream(seed * 0xD1B54A32D192ED03ULL + stream) {}

std::uint64_t RandomStream::nextU64() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double RandomStream::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_normal_;
  }
  const double u1 = 1.0 - uniform();  // (0, 1]: never log(0); drawn before u2
  const double u2 = uniform();
  const auto [first, second] = boxMuller(u1, u2);
  spare_normal_ = second;
  has_spare_ = true;
  return first;
}

}  // namespace vine
