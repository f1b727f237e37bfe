#include "vine/workspace.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vine/demand.hpp"
#include "vine/number_text.hpp"
#include "vine/random.hpp"

namespace vine {

void WorkspaceSweepOptions::validate(const RobotLimits& limits) const {
  if (samples == 0) throw InvalidInput("samples: must be > 0");
  if (chunk_size == 0) throw InvalidInput("chunk_size: must be > 0");
  if (fixed_alpha && (!std::isfinite(alpha) || alpha < limits.alpha_min ||
                      alpha > limits.alpha_max)) {
    throw InvalidInput("alpha: " + formatNumber(alpha) + " is outside the robot's limits [" +
                       formatNumber(limits.alpha_min) + ", " + formatNumber(limits.alpha_max) +
                       "]");
  }
}

std::uint64_t sweepWorkspace(
    const KinematicsModel& model, const WorkspaceSweepOptions& options,
    const std::function<void(const std::vector<WorkspaceSample>& chunk)>& on_chunk) {
  const RobotLimits& limits = model.robot().limits;
  options.validate(limits);
  RandomStream rng(options.seed);  // the same samples on every platform (vine/random.hpp)
  std::vector<WorkspaceSample> chunk(std::min<std::uint64_t>(options.chunk_size, options.samples));
  std::uint64_t produced = 0;
  while (produced < options.samples) {
    const std::size_t n = std::min<std::uint64_t>(chunk.size(), options.samples - produced);
    for (std::size_t k = 0; k < n; ++k) {
      WorkspaceSample& s = chunk[k];
      s.alpha = options.fixed_alpha ? options.alpha : rng.uniform(limits.alpha_min, limits.alpha_max);
      for (int i = 0; i < kNumSpams; ++i) s.pressures_kpa[i] = rng.uniform(0.0, limits.max_pressure_kpa);
      s.p_BaseTip_Base =
          tipPositionFromArcCoordinates<double>(model.arcCoordinates(s.alpha, s.pressures_kpa));
    }
    if (n < chunk.size()) chunk.resize(n);  // last, short chunk only
    on_chunk(chunk);
    produced += n;
  }
  return produced;
}

}  // namespace vine
