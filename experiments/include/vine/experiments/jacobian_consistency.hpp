#pragma once
// Consistency of the Jacobians over the workspace (Fig. 12, Eqs. 48-49). At each sampled
// configuration q = (alpha, p) of Eq. 32 and for each pressure column i, the Jacobian's
// column J^(i)(q) is compared with the column J0^(i) of the straight robot:
//
//     ratio_i = |J^(i)| / |J0^(i)|,     angle_i = angle(J^(i), J0^(i)),
//     Eq. 48:  (mean_i |J^(i)| - mean_i |J0^(i)|) / mean_i |J^(i)|,    Eq. 49: mean_i angle_i.
//
// Definition used: J0 is the straight robot (p = 0) at the same alpha, so the comparison is
// of the pressure dependence alone (J_s grows linearly with alpha, Sec. IV-B, which the
// length-aware gains undo). Three Jacobians are compared: the image Jacobian J_s of Eq. 34
// (target centred, far target, beta = 0; the one the servo calibrates) and the physical
// Jacobian's angular rows (tip angular velocity, base frame) and linear rows (tip velocity,
// base frame), each as a 3-vector column.
#include <array>
#include <cstdint>
#include <vector>

#include "vine/kinematics.hpp"

namespace vine::experiments {

enum class JacobianKind { kImage = 0, kAngular = 1, kLinear = 2 };
inline constexpr int kJacobianKinds = 3;
const char* jacobianKindName(JacobianKind kind);  // "image", "physical_angular", "physical_linear"

struct ColumnComparison {
  std::array<double, kNumSpams> ratio{};
  std::array<double, kNumSpams> angle_deg{};
  double eq48 = 0.0;      // normalised magnitude error
  double eq49_deg = 0.0;  // mean direction error
};

struct ConsistencySample {
  double alpha = 1.0;
  Pressures pressures_kpa = Pressures::Zero();
  Eigen::Vector3d p_BaseTip_Base = Eigen::Vector3d::Zero();
  std::array<ColumnComparison, kJacobianKinds> kinds;
};

struct ConsistencySummary {
  double ratio_min = 0.0, ratio_max = 0.0;  // over every column and sample
  double angle_max_deg = 0.0, angle_mean_deg = 0.0;
  double eq48_max_abs = 0.0, eq49_max_deg = 0.0;
};

struct JacobianConsistency {
  std::vector<ConsistencySample> samples;
  std::array<ConsistencySummary, kJacobianKinds> summary;
};

/// Compares the three Jacobians at `samples` seeded uniform samples of Eq. 32.
JacobianConsistency jacobianConsistency(const KinematicsModel& model, std::uint64_t samples, std::uint64_t seed);

/// The comparison of one column set against the straight robot's (both 2 x 3 or 3 x 3).
ColumnComparison compareColumns(const Eigen::MatrixXd& J, const Eigen::MatrixXd& J0);

}  // namespace vine::experiments
