#include "internal.hpp"

#include <ceres/rotation.h>

namespace vine::calibration_internal {

// Names of the physical values, slot by slot (RobotParameters fields; JSON keys).
const std::array<std::string, slot::kCount> kSlotNames = {
    "backbone.equilibrium_length_m",
    "spams[0].equilibrium_length_m",
    "spams[1].equilibrium_length_m",
    "spams[2].equilibrium_length_m",
    "spams[0].stiffness_per_kpa_n_per_m",
    "spams[1].stiffness_per_kpa_n_per_m",
    "spams[2].stiffness_per_kpa_n_per_m",
    "backbone.axial_stiffness_n_per_m",
    "backbone.bending_stiffness_nm_per_rad",
    "spams[0].angle_rad",
    "spams[1].angle_rad",
    "spams[2].angle_rad",
    "base_in_tracker.rotation_rad[0]",
    "base_in_tracker.rotation_rad[1]",
    "base_in_tracker.rotation_rad[2]",
    "base_in_tracker.translation_m[0]",
    "base_in_tracker.translation_m[1]",
    "base_in_tracker.translation_m[2]"};

Scales scalesOf(const RobotParameters& robot, const RigidTransform& base_in_tracker) {
  Scales s;
  s.half_diameter_m = 0.5 * robot.backbone.diameter_m;
  s.length_m = robot.backbone.equilibrium_length_m;
  for (int i = 0; i < kNumSpams; ++i) s.spam_stiffness[i] = robot.spams[i].stiffness_per_kpa_n_per_m;
  s.axial_stiffness = robot.backbone.axial_stiffness_n_per_m;
  s.bending_stiffness = robot.backbone.bending_stiffness_nm_per_rad;
  s.R0_TrackerBase = base_in_tracker.R_TrackerBase;
  return s;
}

Internal internalFromPhysical(const RobotParameters& robot, const RigidTransform& base_in_tracker,
                              const Scales& s) {
  Internal q{};
  q[slot::kLength] = robot.backbone.equilibrium_length_m / s.length_m;
  for (int i = 0; i < kNumSpams; ++i) {
    q[slot::kSpamLength + i] =
        robot.spams[i].equilibrium_length_m / robot.backbone.equilibrium_length_m;
    q[slot::kSpamStiffness + i] = robot.spams[i].stiffness_per_kpa_n_per_m / s.spam_stiffness[i];
    q[slot::kAngle + i] = robot.spams[i].angle_rad;
  }
  q[slot::kAxialStiffness] = robot.backbone.axial_stiffness_n_per_m / s.axial_stiffness;
  q[slot::kBendingStiffness] = robot.backbone.bending_stiffness_nm_per_rad / s.bending_stiffness;
  for (int a = 0; a < 3; ++a) {  // w = 0: the rotation is carried by R0_TrackerBase
    q[slot::kTranslation + a] = base_in_tracker.p_TrackerBase_Tracker[a] / s.length_m;
  }
  return q;
}

RobotParameters robotFromInternal(const Internal& q, const Scales& s, RobotParameters robot) {
  const SlotVector<double> v = physicalFromInternal(q.data(), s);
  robot.backbone.equilibrium_length_m = v[slot::kLength];
  robot.backbone.axial_stiffness_n_per_m = v[slot::kAxialStiffness];
  robot.backbone.bending_stiffness_nm_per_rad = v[slot::kBendingStiffness];
  for (int i = 0; i < kNumSpams; ++i) {
    robot.spams[i].equilibrium_length_m = v[slot::kSpamLength + i];
    robot.spams[i].stiffness_per_kpa_n_per_m = v[slot::kSpamStiffness + i];
    robot.spams[i].angle_rad = v[slot::kAngle + i];
  }
  return robot;
}

Eigen::Matrix3d rotationFromAngleAxis(const double* w) {
  Eigen::Matrix3d R;  // ceres writes column-major, Eigen's default
  ceres::AngleAxisToRotationMatrix(w, R.data());
  return R;
}

RigidTransform transformFromInternal(const Internal& q, const Scales& s) {
  const SlotVector<double> v = physicalFromInternal(q.data(), s);
  RigidTransform t;
  t.R_TrackerBase = s.R0_TrackerBase * rotationFromAngleAxis(q.data() + slot::kRotation);
  t.p_TrackerBase_Tracker = v.segment<3>(slot::kTranslation);
  return t;
}

// D_internal_physical: the 18x18 Jacobian of the physical values in the internal ones (Jets).
Eigen::Matrix<double, slot::kCount, slot::kCount> D_internal_physical(const Internal& q,
                                                                      const Scales& s) {
  using Jet = ceres::Jet<double, slot::kCount>;
  std::array<Jet, slot::kCount> q_jet;
  for (int k = 0; k < slot::kCount; ++k) q_jet[k] = Jet(q[k], k);
  const SlotVector<Jet> v = physicalFromInternal(q_jet.data(), s);
  Eigen::Matrix<double, slot::kCount, slot::kCount> D;
  for (int j = 0; j < slot::kCount; ++j) D.row(j) = v[j].v.transpose();
  return D;
}

}  // namespace vine::calibration_internal
