#pragma once
// Workspace analysis (paper Sec. III-E, Eq. 32): forward kinematics of random joint
// samples over [alpha_min, alpha_max] x [0, p_max]^3, or over the pressure cube alone at a
// fixed alpha (the "steering surface" of Fig. 8a/c).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "vine/kinematics.hpp"

namespace vine {

struct WorkspaceSweepOptions {
  std::uint64_t samples = 100000;
  std::uint64_t seed = 1;
  bool fixed_alpha = false;  // true: steering surface at `alpha` only
  double alpha = 1.0;        // used when fixed_alpha
  std::size_t chunk_size = 4096;

  /// Throws vine::InvalidInput naming the field.
  void validate(const RobotLimits& limits) const;
};

struct WorkspaceSample {
  double alpha;
  Pressures pressures_kpa;
  Eigen::Vector3d p_BaseTip_Base;
};

/// Calls `on_chunk` with consecutive chunks of samples (the buffer is reused: no allocation
/// per sample); returns the number of samples produced. Same seed, same samples.
std::uint64_t sweepWorkspace(
    const KinematicsModel& model, const WorkspaceSweepOptions& options,
    const std::function<void(const std::vector<WorkspaceSample>& chunk)>& on_chunk);

}  // namespace vine
