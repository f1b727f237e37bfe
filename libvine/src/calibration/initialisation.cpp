#include "internal.hpp"

#include <cmath>

#include "vine/angles.hpp"
#include "vine/kinematics.hpp"

namespace vine::calibration_internal {
namespace {

// A primary-direction trial (Sec. V-A): only sPAM i pressurised, so the tip bends toward psi_i.
int primarySpamOf(const TipSample& s) {
  int spam = -1;
  for (int i = 0; i < kNumSpams; ++i) {
    if (s.pressures_kpa[i] == 0.0) continue;
    if (spam >= 0) return -1;
    spam = i;
  }
  return spam;
}

double wrapToPi(double angle_rad) { return std::remainder(angle_rad, 2.0 * kPi); }

// The bending direction of each sPAM's primary trials in the base frame: the angle of the
// summed lateral tip offsets, from trials that bend more than 5% of the length.
std::array<std::optional<double>, kNumSpams> trialDirections(
    const RobotParameters& robot, const std::vector<TipSample>& samples,
    const std::vector<std::size_t>& indices) {
  std::array<Eigen::Vector2d, kNumSpams> lateral_sum;
  lateral_sum.fill(Eigen::Vector2d::Zero());
  std::array<bool, kNumSpams> seen{};
  for (std::size_t j : indices) {
    const int i = primarySpamOf(samples[j]);
    if (i < 0) continue;
    const Eigen::Vector3d& p_Base = samples[j].x_tracker_m;  // data in the base frame
    if (p_Base.head<2>().norm() < 0.05 * samples[j].alpha * robot.backbone.equilibrium_length_m) {
      continue;
    }
    lateral_sum[i] += p_Base.head<2>();
    seen[i] = true;
  }
  std::array<std::optional<double>, kNumSpams> directions;
  for (int i = 0; i < kNumSpams; ++i) {
    if (seen[i]) directions[i] = std::atan2(lateral_sum[i].y(), lateral_sum[i].x());
  }
  return directions;
}

// In the base frame the primary-direction trials give the sPAM angles directly: the angle of
// the summed lateral offsets of each sPAM's trials.
RobotParameters anglesFromTrialDirections(const RobotParameters& robot,
                                          const std::vector<TipSample>& samples,
                                          const std::vector<std::size_t>& fit,
                                          std::array<bool, kNumSpams>& from_trials) {
  const auto directions = trialDirections(robot, samples, fit);
  RobotParameters out = robot;
  for (int i = 0; i < kNumSpams; ++i) {
    if (!directions[i]) continue;
    const double psi0 = robot.spams[i].angle_rad;
    out.spams[i].angle_rad = psi0 + wrapToPi(*directions[i] - psi0);
    from_trials[i] = true;
  }
  return out;
}

// Mean measured tip of each sPAM's primary-direction trials (tracker frame).
std::array<std::optional<Eigen::Vector3d>, kNumSpams> meanTrialTips(
    const std::vector<TipSample>& samples, const std::vector<std::size_t>& fit) {
  std::array<Eigen::Vector3d, kNumSpams> sum;
  sum.fill(Eigen::Vector3d::Zero());
  std::array<int, kNumSpams> count{};
  for (std::size_t j : fit) {
    const int i = primarySpamOf(samples[j]);
    if (i < 0) continue;
    sum[i] += samples[j].x_tracker_m;
    ++count[i];
  }
  std::array<std::optional<Eigen::Vector3d>, kNumSpams> mean;
  for (int i = 0; i < kNumSpams; ++i) {
    if (count[i] > 0) mean[i] = sum[i] / count[i];
  }
  return mean;
}

}  // namespace

std::vector<Eigen::Vector3d> predictedBaseTips(const RobotParameters& robot,
                                               const std::vector<TipSample>& samples,
                                               const std::vector<std::size_t>& indices) {
  const KinematicsModel model(robot);
  std::vector<Eigen::Vector3d> tips;
  tips.reserve(indices.size());
  for (std::size_t j : indices) {
    tips.push_back(model.tipPose(samples[j].alpha, samples[j].pressures_kpa).p_BaseTip_Base);
  }
  return tips;
}

RigidTransform registrationOf(const RobotParameters& robot, const std::vector<TipSample>& samples,
                              const std::vector<std::size_t>& indices) {
  std::vector<Eigen::Vector3d> measured;
  measured.reserve(indices.size());
  for (std::size_t j : indices) measured.push_back(samples[j].x_tracker_m);
  return registerPointSets(predictedBaseTips(robot, samples, indices), measured);
}

// The start of the fit: the closed-form registration of the initial model's tips, and in the
// base frame the sPAM angles of the primary-direction trials (exact there). With registration
// the trials give a second start instead (restartFromTrials): read in the closed-form frame
// their directions are no better than the initial file's angles, because a model with wrong
// parameters tilts that frame (by 10-30 degrees on the test robots, docs/calibration.md).
CalibrationInitialisation initialise(const RobotParameters& initial,
                                     const std::vector<TipSample>& samples,
                                     const std::vector<std::size_t>& fit,
                                     const CalibrationOptions& o) {
  CalibrationInitialisation init;
  init.robot = initial;
  if (o.register_tracker) {
    init.base_in_tracker = registrationOf(init.robot, samples, fit);
  } else if (o.fit_robot && o.fit_angles) {
    init.robot = anglesFromTrialDirections(initial, samples, fit, init.angle_from_trials);
  }
  return init;
}

// The sPAM angles from the three primary-direction trials alone, in no frame (Sec. V-A): with
// one pressure P in each sPAM the three tips lie near a circle about the base axis, so
// psi_i - psi_1 are the central angles of the circle through them, counterclockwise about base
// +z. Which side of the circle's plane +z is on the trials cannot tell (and a registration
// cannot either: a wrong numbering of the sPAMs mirrors the tip cloud, and the closed-form
// fit then flips base z), so both orientations are returned, anchored at psi_1 (the gauge).
std::vector<RobotParameters> anglesFromTrialCircle(const RobotParameters& robot,
                                                   const std::vector<TipSample>& samples,
                                                   const std::vector<std::size_t>& fit) {
  const auto tips = meanTrialTips(samples, fit);
  if (!tips[0] || !tips[1] || !tips[2]) return {};
  const Eigen::Vector3d a = *tips[0] - *tips[2], b = *tips[1] - *tips[2];
  const Eigen::Vector3d normal = a.cross(b);
  if (normal.norm() < 1e-6 * a.norm() * b.norm()) return {};  // collinear tips
  const Eigen::Vector3d center =
      *tips[2] + (a.squaredNorm() * b - b.squaredNorm() * a).cross(normal) / (2.0 * normal.squaredNorm());
  const Eigen::Vector3d first = (*tips[0] - center).normalized();
  std::vector<RobotParameters> candidates;
  for (const Eigen::Vector3d& up : {normal.normalized(), Eigen::Vector3d(-normal.normalized())}) {
    RobotParameters out = robot;
    for (int i = 1; i < kNumSpams; ++i) {
      const Eigen::Vector3d v = (*tips[i] - center).normalized();
      const double relative = std::atan2(up.dot(first.cross(v)), first.dot(v));
      const double psi0 = robot.spams[i].angle_rad;
      out.spams[i].angle_rad = psi0 + wrapToPi(robot.spams[0].angle_rad + relative - psi0);
    }
    candidates.push_back(out);
  }
  return candidates;
}

// RMS distance between the measured tips and the registered tips of `robot`.
double registrationRms(const RobotParameters& robot, const RigidTransform& base_in_tracker,
                       const std::vector<TipSample>& samples, const std::vector<std::size_t>& fit) {
  const std::vector<Eigen::Vector3d> tips = predictedBaseTips(robot, samples, fit);
  double sum = 0.0;
  for (std::size_t k = 0; k < fit.size(); ++k) {
    sum += (base_in_tracker.trackerFromBase(tips[k]) - samples[fit[k]].x_tracker_m).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(fit.size()));
}

}  // namespace vine::calibration_internal
