#pragma once
// The residual of the calibration (Sec. V-A), differentiated by Jets.
#include <ceres/rotation.h>

#include "internal.hpp"
#include "vine/kinematics.hpp"
#include "vine/reduced_equilibrium.hpp"

namespace vine::calibration_internal {

// ---- The residual ----
//
// r_j = (R0_TrackerBase exp([w]x) p_BaseTip_Base(theta; alpha_j, p_j) + p_TrackerBase_Tracker
//        - x_measured_j) / sigma, with p_BaseTip_Base from the reduced equilibrium (Eqs. 7, 13,
// 14, 21-26) and the constant-curvature tip (Eq. 15, DESIGN.md form), differentiated by Jets.
class TipResidual {
 public:
  TipResidual(const TipSample& sample, const Scales& scales, double inverse_unit)
      : sample_(sample), scales_(scales), inverse_unit_(inverse_unit) {}

  template <typename T>
  bool operator()(const T* q, T* residual) const {
    using std::cos;
    using std::sin;
    const SlotVector<T> v = physicalFromInternal(q, scales_);
    const BackboneGeometry<T> backbone{T(scales_.half_diameter_m), v[slot::kLength],
                                       v[slot::kAxialStiffness], v[slot::kBendingStiffness]};
    std::array<SpamGeometry<T>, kNumSpams> spams;
    for (int i = 0; i < kNumSpams; ++i) {
      spams[i] = {cos(v[slot::kAngle + i]), sin(v[slot::kAngle + i]),
                  v[slot::kSpamStiffness + i], v[slot::kSpamLength + i]};
    }
    const Eigen::Matrix<T, 3, 1> p_BaseTip_Base = tipPositionFromArcCoordinates<T>(
        solveArcCoordinates(backbone, spams, T(sample_.alpha), sample_.pressures_kpa));
    Eigen::Matrix<T, 3, 1> p_rotated;  // exp([w]x) p_BaseTip_Base
    ceres::AngleAxisRotatePoint(v.data() + slot::kRotation, p_BaseTip_Base.data(),
                                p_rotated.data());
    const Eigen::Matrix<T, 3, 1> x_tracker = scales_.R0_TrackerBase.cast<T>() * p_rotated +
                                             v.template segment<3>(slot::kTranslation);
    for (int a = 0; a < 3; ++a) {
      residual[a] = (x_tracker[a] - T(sample_.x_tracker_m[a])) * inverse_unit_;
    }
    return true;
  }

 private:
  TipSample sample_;
  const Scales& scales_;  // owned by calibrate(); re-centred after the solve
  double inverse_unit_;
};

}  // namespace vine::calibration_internal
