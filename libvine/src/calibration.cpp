#include "vine/calibration.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/number_text.hpp"
#include "vine/reduced_equilibrium.hpp"

namespace vine {
namespace {

constexpr double kMedianNormOfUnitGaussian = 1.5382;  // median of |n|, n ~ N(0, I_3)

// ---- The internal parameter vector (one Ceres block of 18) ----
//
// Every entry is dimensionless or in radians and O(1), so every Jacobian column has the
// scale of the robot's length in metres: the problem is well conditioned and a relative
// singular value of the Jacobian means the same for every parameter (the rank test below).
// l_i_eq enters as the ratio l_i_eq / l_eq, so that the box bound (0, 1) keeps every sPAM
// contracting (l_i_eq < l_eq, RobotParameters::validate()).
namespace slot {
constexpr int kLength = 0;           // l_eq / l_eq0
constexpr int kSpamLength = 1;       // + i: l_i_eq / l_eq
constexpr int kSpamStiffness = 4;    // + i: k_i / k_i0
constexpr int kAxialStiffness = 7;   // K / K0 (the stiffness gauge)
constexpr int kBendingStiffness = 8; // kappa / kappa0
constexpr int kAngle = 9;            // + i: psi_i [rad]
constexpr int kRobotEnd = 12;
constexpr int kRotation = 12;        // + a: w [rad], R_TrackerBase = R0_TrackerBase exp([w]x)
constexpr int kTranslation = 15;     // + a: p_TrackerBase_Tracker / l_eq0
constexpr int kCount = 18;
}  // namespace slot

using Internal = std::array<double, slot::kCount>;
template <typename T>
using SlotVector = Eigen::Matrix<T, slot::kCount, 1>;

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

// The constants that turn the internal vector into physical values.
struct Scales {
  double half_diameter_m = 0.0;  // c (measured, not fitted)
  double length_m = 0.0;         // l_eq0
  std::array<double, kNumSpams> spam_stiffness{};
  double axial_stiffness = 0.0, bending_stiffness = 0.0;
  Eigen::Matrix3d R0_TrackerBase = Eigen::Matrix3d::Identity();
};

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

// The physical values in slot order: l_eq, l_i_eq, k_i, K, kappa [SI], psi_i, w [rad],
// p_TrackerBase_Tracker [m]. The one place that knows the parameterisation: the residual, the
// fitted robot and the covariance transform (by Jets) all go through it.
template <typename T>
SlotVector<T> physicalFromInternal(const T* q, const Scales& s) {
  SlotVector<T> v;
  v[slot::kLength] = q[slot::kLength] * s.length_m;
  for (int i = 0; i < kNumSpams; ++i) {
    v[slot::kSpamLength + i] = q[slot::kSpamLength + i] * v[slot::kLength];
    v[slot::kSpamStiffness + i] = q[slot::kSpamStiffness + i] * s.spam_stiffness[i];
    v[slot::kAngle + i] = q[slot::kAngle + i];
  }
  v[slot::kAxialStiffness] = q[slot::kAxialStiffness] * s.axial_stiffness;
  v[slot::kBendingStiffness] = q[slot::kBendingStiffness] * s.bending_stiffness;
  for (int a = 0; a < 3; ++a) {
    v[slot::kRotation + a] = q[slot::kRotation + a];
    v[slot::kTranslation + a] = q[slot::kTranslation + a] * s.length_m;
  }
  return v;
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

// ---- What is held ----

struct HeldSlot {
  int slot;
  std::string reason;
};

const char* kStiffnessGauge =
    "gauge: scaling K, kappa and every k_i together changes no tip position; K is held at the "
    "initial value, so the fitted stiffnesses are relative to it";
const char* kAngleGauge =
    "gauge: a common offset of every psi_i is traded exactly against the registration's "
    "rotation about base z; psi_1 is held at the initial value";

std::vector<HeldSlot> heldSlots(const CalibrationOptions& o) {
  std::vector<HeldSlot> held;
  if (!o.fit_robot) {
    for (int k = 0; k < slot::kRobotEnd; ++k) held.push_back({k, "registration alone: robot held"});
  } else {
    held.push_back({slot::kAxialStiffness, kStiffnessGauge});
    if (!o.fit_angles) {
      for (int i = 0; i < kNumSpams; ++i) {
        held.push_back({slot::kAngle + i, "fix-angles: held at the initial value"});
      }
    } else if (o.register_tracker) {
      held.push_back({slot::kAngle, kAngleGauge});
    }
  }
  if (!o.register_tracker) {
    for (int a = 0; a < 6; ++a) {
      held.push_back({slot::kRotation + a, "base-frame: data already in the base frame"});
    }
  }
  return held;
}

std::vector<int> freeSlots(const std::vector<HeldSlot>& held) {
  std::vector<int> free;
  for (int k = 0; k < slot::kCount; ++k) {
    if (std::none_of(held.begin(), held.end(), [k](const HeldSlot& h) { return h.slot == k; })) {
      free.push_back(k);
    }
  }
  return free;
}

// ---- Input checks ----

void checkSamples(const std::vector<TipSample>& samples) {
  for (std::size_t j = 0; j < samples.size(); ++j) {
    try {
      checkTipSample(samples[j]);
    } catch (const InvalidInput& e) {
      throw InvalidInput("sample " + std::to_string(j + 1) + ": " + e.what());
    }
  }
  const bool one_pressure = std::all_of(samples.begin(), samples.end(), [&](const TipSample& s) {
    return s.pressures_kpa == samples.front().pressures_kpa;
  });
  if (!samples.empty() && one_pressure) {
    const Pressures& p = samples.front().pressures_kpa;
    throw InvalidInput("p1_kpa,p2_kpa,p3_kpa: all " + std::to_string(samples.size()) +
                       " samples are at the same pressures (" + formatNumber(p[0]) + ", " +
                       formatNumber(p[1]) + ", " + formatNumber(p[2]) +
                       ") kPa: nothing to identify; vary the pressures (Sec. V-A: 50 random "
                       "triples)");
  }
}

std::vector<std::string> limitWarnings(const RobotLimits& limits,
                                       const std::vector<TipSample>& samples) {
  const std::size_t outside = std::count_if(samples.begin(), samples.end(), [&](const TipSample& s) {
    return s.alpha < limits.alpha_min || s.alpha > limits.alpha_max ||
           s.pressures_kpa.maxCoeff() > limits.max_pressure_kpa;
  });
  if (outside == 0) return {};
  return {std::to_string(outside) + " samples lie outside the robot's limits (alpha in [" +
          formatNumber(limits.alpha_min) + ", " + formatNumber(limits.alpha_max) +
          "], p <= " + formatNumber(limits.max_pressure_kpa) + " kPa); they were fitted anyway"};
}

// Deterministic split: a Fisher-Yates shuffle by SyntheticRandom, the first share held out.
void splitHoldout(std::size_t n, const CalibrationOptions& o, std::vector<std::size_t>& fit,
                  std::vector<std::size_t>& holdout) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::size_t count = 0;
  if (o.holdout_fraction > 0.0) {
    count = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(o.holdout_fraction * n)));
    SyntheticRandom random(o.holdout_seed);
    for (std::size_t i = n; i > 1; --i) {
      const auto j = static_cast<std::size_t>(random.uniform(0.0, static_cast<double>(i)));
      std::swap(order[i - 1], order[std::min(j, i - 1)]);
    }
  }
  holdout.assign(order.begin(), order.begin() + std::min(count, n));
  fit.assign(order.begin() + std::min(count, n), order.end());
  std::sort(holdout.begin(), holdout.end());
  std::sort(fit.begin(), fit.end());
}

// ---- Initialisation ----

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

// ---- The Ceres problem ----

std::unique_ptr<ceres::LossFunction> lossOf(const CalibrationOptions& o, double unit_m) {
  const double scale = o.loss_scale_m / unit_m;
  switch (o.loss) {
    case RobustLoss::kHuber: return std::make_unique<ceres::HuberLoss>(scale);
    case RobustLoss::kCauchy: return std::make_unique<ceres::CauchyLoss>(scale);
    case RobustLoss::kNone: return nullptr;
  }
  return nullptr;
}

struct Bound {
  int slot;
  double lower, upper;
};

// Box bounds that keep the model physical (stiffnesses and lengths > 0, l_i_eq < l_eq) and
// the search in a sane region (factors of the initial values).
std::vector<Bound> boundsFor(const Internal& q0) {
  std::vector<Bound> bounds = {{slot::kLength, 0.2, 5.0},
                               {slot::kAxialStiffness, 1e-4, 1e4},
                               {slot::kBendingStiffness, 1e-4, 1e4}};
  for (int i = 0; i < kNumSpams; ++i) {
    const double ratio0 = q0[slot::kSpamLength + i];
    bounds.push_back({slot::kSpamLength + i, std::min(0.05, 0.5 * ratio0),
                      std::max(1.0 - 1e-6, ratio0)});
    bounds.push_back({slot::kSpamStiffness + i, 1e-4, 1e4});
  }
  return bounds;
}

// Everything the residuals point to lives here, declared before (so destroyed after) the
// ceres::Problem that refers to it.
struct CalibrationProblem {
  std::unique_ptr<ceres::LossFunction> loss;
  Internal q{};
  Scales scales;
  std::vector<Bound> bounds;
  ceres::Problem problem;

  CalibrationProblem()
      : problem([] {
          ceres::Problem::Options options;
          options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
          return options;
        }()) {}
};

void buildProblem(CalibrationProblem& p, const std::vector<TipSample>& samples,
                  const std::vector<std::size_t>& fit, const std::vector<HeldSlot>& held,
                  const CalibrationOptions& o, double unit_m) {
  p.loss = lossOf(o, unit_m);
  for (std::size_t j : fit) {
    auto* cost = new ceres::AutoDiffCostFunction<TipResidual, 3, slot::kCount>(
        new TipResidual(samples[j], p.scales, 1.0 / unit_m));
    p.problem.AddResidualBlock(cost, p.loss.get(), p.q.data());
  }
  std::vector<int> constant;
  for (const HeldSlot& h : held) constant.push_back(h.slot);
  if (!constant.empty()) {
    p.problem.SetManifold(p.q.data(), new ceres::SubsetManifold(slot::kCount, constant));
  }
  p.bounds = boundsFor(p.q);
  for (const Bound& b : p.bounds) {
    p.problem.SetParameterLowerBound(p.q.data(), b.slot, b.lower);
    p.problem.SetParameterUpperBound(p.q.data(), b.slot, b.upper);
  }
}

ceres::Solver::Summary solve(CalibrationProblem& p, const CalibrationOptions& o) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = o.max_iterations;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.gradient_tolerance = 1e-16;
  options.logging_type = ceres::SILENT;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &p.problem, &summary);
  if (!summary.IsSolutionUsable()) {
    throw std::runtime_error("calibration failed: " + summary.message);
  }
  return summary;
}

// After the solve, carry the rotation in R0 again (w = 0), so that the covariance of w is the
// covariance of delta in R_TrackerBase exp([delta]x). The residuals see the same values.
void recentreRotation(CalibrationProblem& p) {
  p.scales.R0_TrackerBase = p.scales.R0_TrackerBase * rotationFromAngleAxis(p.q.data() + slot::kRotation);
  for (int a = 0; a < 3; ++a) p.q[slot::kRotation + a] = 0.0;
}

struct FitSetup {
  const std::vector<TipSample>& samples;
  const std::vector<std::size_t>& fit;
  const std::vector<HeldSlot>& held;
  const CalibrationOptions& options;
  double unit_m;
};

struct Solved {
  std::unique_ptr<CalibrationProblem> problem;  // not movable: Ceres points into it
  ceres::Solver::Summary summary;
};

Solved solveFrom(const FitSetup& setup, const RobotParameters& robot,
                 const RigidTransform& base_in_tracker) {
  Solved solved{std::make_unique<CalibrationProblem>(), {}};
  CalibrationProblem& p = *solved.problem;
  p.scales = scalesOf(robot, base_in_tracker);
  p.q = internalFromPhysical(robot, base_in_tracker, p.scales);
  buildProblem(p, setup.samples, setup.fit, setup.held, setup.options, setup.unit_m);
  solved.summary = solve(p, setup.options);
  recentreRotation(p);
  return solved;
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

// With registration, a second start from the trials' angles: the fit of Sec. V-A is not convex
// in the angles, and an initial file far off (e.g. with the sPAMs numbered the other way round)
// ends in a local minimum. Of the two trial-circle orientations the one whose closed-form
// registration fits better (a mirrored numbering fits badly) is solved from that
// registration; the lower final cost of the two fits wins.
void restartFromTrials(const FitSetup& setup, const RobotParameters& initial, Solved& solved,
                       CalibrationInitialisation& init) {
  std::optional<RobotParameters> best;
  RigidTransform best_registration;
  double best_rms = HUGE_VAL;
  for (const RobotParameters& candidate : anglesFromTrialCircle(initial, setup.samples, setup.fit)) {
    const RigidTransform registration = registrationOf(candidate, setup.samples, setup.fit);
    const double rms = registrationRms(candidate, registration, setup.samples, setup.fit);
    if (rms < best_rms) {
      best = candidate;
      best_registration = registration;
      best_rms = rms;
    }
  }
  if (!best) return;
  Solved restarted;
  try {
    restarted = solveFrom(setup, *best, best_registration);
  } catch (const std::runtime_error&) {
    return;  // a failed second start leaves the first fit
  }
  if (restarted.summary.final_cost < solved.summary.final_cost * (1.0 - 1e-9)) {
    solved = std::move(restarted);
    init.robot = *best;
    init.base_in_tracker = best_registration;
    init.angle_from_trials = {false, true, true};
  }
}

// ---- Identifiability and covariance ----

struct Identifiability {
  std::vector<Eigen::VectorXd> null_directions;  // over the 18 slots, unit norm
  std::vector<double> relative_singular_values;  // of each null direction
};

// Directions with relative singular value below sqrt(1e-14) (Ceres' DENSE_SVD test) are
// treated as not identified by the data.
constexpr double kRankTolerance = 1e-7;

Identifiability analyseJacobian(CalibrationProblem& p, const std::vector<int>& free) {
  double cost = 0.0;
  ceres::CRSMatrix crs;
  p.problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  }
  VINE_DEMAND(J.cols() == static_cast<Eigen::Index>(free.size()));
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  Identifiability id;
  for (Eigen::Index k = 0; k < sigma.size(); ++k) {
    const double relative = sigma[0] > 0.0 ? sigma[k] / sigma[0] : 0.0;
    if (relative >= kRankTolerance) continue;
    Eigen::VectorXd direction = Eigen::VectorXd::Zero(slot::kCount);
    for (std::size_t f = 0; f < free.size(); ++f) direction[free[f]] = svd.matrixV()(f, k);
    id.null_directions.push_back(direction);
    id.relative_singular_values.push_back(relative);
  }
  return id;
}

std::string describeDirection(const Eigen::VectorXd& direction, double relative_singular_value) {
  std::string text = "the data cannot identify the direction";
  for (int k = 0; k < slot::kCount; ++k) {
    if (std::abs(direction[k]) < 0.05) continue;
    char weight[32];
    std::snprintf(weight, sizeof weight, " %+.2f ", direction[k]);
    text += weight + kSlotNames[k];
  }
  char tail[96];
  std::snprintf(tail, sizeof tail, " (relative singular value %.1e); these get no std dev",
                relative_singular_value);
  return text + tail;
}

// Which physical values depend on an unidentified direction or on a slot at its bound.
std::array<bool, slot::kCount> unreliableValues(const Identifiability& id,
                                                const std::vector<int>& at_bound,
                                                const Eigen::Matrix<double, 18, 18>& D) {
  std::array<bool, slot::kCount> involved{};
  for (const Eigen::VectorXd& d : id.null_directions) {
    for (int k = 0; k < slot::kCount; ++k) involved[k] = involved[k] || std::abs(d[k]) >= 0.05;
  }
  for (int k : at_bound) involved[k] = true;
  std::array<bool, slot::kCount> unreliable{};
  for (int j = 0; j < slot::kCount; ++j) {
    for (int k = 0; k < slot::kCount; ++k) unreliable[j] = unreliable[j] || (involved[k] && D(j, k) != 0.0);
  }
  return unreliable;
}

std::vector<int> slotsAtBound(const CalibrationProblem& p, const std::vector<int>& free) {
  std::vector<int> at_bound;
  for (const Bound& b : p.bounds) {
    if (std::find(free.begin(), free.end(), b.slot) == free.end()) continue;
    const double v = p.q[b.slot];
    if (v <= b.lower * (1.0 + 1e-6) || v >= b.upper - 1e-6 * b.upper) at_bound.push_back(b.slot);
  }
  return at_bound;
}

// Std devs of the physical values: Ceres' covariance of the internal vector (DENSE_SVD, the
// unidentified directions dropped), mapped by D_internal_physical and scaled by the residual
// variance 2 cost / (N - p) unless the residuals are already whitened by the known noise.
std::optional<SlotVector<double>> physicalVariances(CalibrationProblem& p, const Identifiability& id,
                                                    double variance_scale) {
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  options.null_space_rank = static_cast<int>(id.null_directions.size());
  ceres::Covariance covariance(options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{p.q.data(), p.q.data()}};
  if (!covariance.Compute(blocks, &p.problem)) return std::nullopt;
  Eigen::Matrix<double, 18, 18, Eigen::RowMajor> C_internal;
  covariance.GetCovarianceBlock(p.q.data(), p.q.data(), C_internal.data());
  const Eigen::Matrix<double, 18, 18> D = D_internal_physical(p.q, p.scales);
  return SlotVector<double>((D * C_internal * D.transpose()).diagonal() * variance_scale);
}

// ---- Result ----

double meanOf(const std::vector<double>& values, const std::vector<std::size_t>& indices) {
  double sum = 0.0;
  for (std::size_t j : indices) sum += values[j];
  return indices.empty() ? 0.0 : sum / static_cast<double>(indices.size());
}

std::vector<Eigen::Vector3d> predictedTrackerTips(const RobotParameters& robot,
                                                  const RigidTransform& base_in_tracker,
                                                  const std::vector<TipSample>& samples) {
  const KinematicsModel model(robot);
  std::vector<Eigen::Vector3d> tips;
  tips.reserve(samples.size());
  for (const TipSample& s : samples) {
    tips.push_back(base_in_tracker.trackerFromBase(model.tipPose(s.alpha, s.pressures_kpa).p_BaseTip_Base));
  }
  return tips;
}

void summariseErrors(CalibrationResult& r, const std::vector<TipSample>& samples) {
  r.predicted_x_tracker_m = predictedTrackerTips(r.robot, r.base_in_tracker, samples);
  for (std::size_t j = 0; j < samples.size(); ++j) {
    r.errors_m.push_back((r.predicted_x_tracker_m[j] - samples[j].x_tracker_m).norm());
  }
  std::vector<double> fit_errors;
  for (std::size_t j : r.fit_indices) fit_errors.push_back(r.errors_m[j]);
  std::sort(fit_errors.begin(), fit_errors.end());
  const std::size_t n = fit_errors.size();
  r.mean_error_m = meanOf(r.errors_m, r.fit_indices);
  r.median_error_m = n % 2 ? fit_errors[n / 2] : 0.5 * (fit_errors[n / 2 - 1] + fit_errors[n / 2]);
  r.max_error_m = fit_errors.back();
  r.noise_estimate_m = r.median_error_m / kMedianNormOfUnitGaussian;
  if (!r.holdout_indices.empty()) r.holdout_mean_error_m = meanOf(r.errors_m, r.holdout_indices);
}

void fillEstimates(CalibrationResult& r, const CalibrationProblem& p, const std::vector<int>& free,
                   const std::vector<HeldSlot>& held,
                   const std::optional<SlotVector<double>>& variances,
                   const std::array<bool, slot::kCount>& unreliable) {
  const SlotVector<double> v = physicalFromInternal(p.q.data(), p.scales);
  auto stdOf = [&](int k) -> std::optional<double> {
    if (!variances || unreliable[k]) return std::nullopt;
    return std::sqrt(std::max(0.0, (*variances)[k]));
  };
  for (int k : free) {
    if (k < slot::kRobotEnd) r.parameters.push_back({kSlotNames[k], v[k], stdOf(k)});
  }
  for (int a = 0; a < 3; ++a) {
    if (std::find(free.begin(), free.end(), slot::kRotation + a) == free.end()) continue;
    r.rotation_std_rad[a] = stdOf(slot::kRotation + a);
    r.translation_std_m[a] = stdOf(slot::kTranslation + a);
  }
  r.fixed.push_back({"backbone.diameter_m", r.robot.backbone.diameter_m,
                     "measured geometry: c = D / 2 is not fitted"});
  bool base_listed = false;
  for (const HeldSlot& h : held) {
    if (h.slot < slot::kRobotEnd) {
      r.fixed.push_back({kSlotNames[h.slot], v[h.slot], h.reason});
    } else if (!base_listed) {
      r.fixed.push_back({"base_in_tracker", 0.0, h.reason + " (identity)"});
      base_listed = true;
    }
  }
}

void addDiagnostics(CalibrationResult& r, const Identifiability& id, const std::vector<int>& at_bound,
                    bool covariance_ok, const CalibrationOptions& o) {
  for (std::size_t k = 0; k < id.null_directions.size(); ++k) {
    r.warnings.push_back(describeDirection(id.null_directions[k], id.relative_singular_values[k]));
  }
  for (int k : at_bound) {
    r.warnings.push_back(kSlotNames[k] + " ended at its bound: the data pull it outside the "
                         "physical range; it gets no std dev");
  }
  if (!covariance_ok) r.warnings.push_back("the covariance could not be computed: no std devs");
  if (o.noise_m && (r.noise_estimate_m > 2.0 * *o.noise_m || r.noise_estimate_m < 0.5 * *o.noise_m)) {
    r.warnings.push_back("the noise estimated from the median error, " +
                         formatNumber(r.noise_estimate_m) + " m, is far from the given noise " +
                         formatNumber(*o.noise_m) +
                         " m: model mismatch or a wrong noise; std devs assume the given noise");
  }
  for (const ParameterEstimate& e : r.parameters) {
    if (e.std_dev && e.name.find("angle") == std::string::npos && *e.std_dev > 0.5 * std::abs(e.value)) {
      r.warnings.push_back(e.name + " is poorly determined (std dev above half its value)");
    }
  }
}

}  // namespace

// ---- Public functions ----

void checkTipSample(const TipSample& s) {
  if (!std::isfinite(s.alpha) || s.alpha <= 0.0) {
    throw InvalidInput("alpha: " + formatNumber(s.alpha) + " must be finite and > 0");
  }
  for (int i = 0; i < kNumSpams; ++i) {
    if (!std::isfinite(s.pressures_kpa[i]) || s.pressures_kpa[i] < 0.0) {
      throw InvalidInput("p" + std::to_string(i + 1) + "_kpa: " +
                         formatNumber(s.pressures_kpa[i]) +
                         " must be finite and >= 0 (the model needs p >= 0)");
    }
  }
  static const char* kPositionColumns[3] = {"x_m", "y_m", "z_m"};
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(s.x_tracker_m[a])) throw InvalidInput(std::string(kPositionColumns[a]) + ": must be finite");
  }
}

RigidTransform registerPointSets(const std::vector<Eigen::Vector3d>& p_Base,
                                 const std::vector<Eigen::Vector3d>& x_Tracker) {
  if (p_Base.size() != x_Tracker.size() || p_Base.size() < 3) {
    throw InvalidInput("registration needs at least 3 corresponding points (got " +
                       std::to_string(p_Base.size()) + " and " + std::to_string(x_Tracker.size()) + ")");
  }
  const auto n = static_cast<Eigen::Index>(p_Base.size());
  Eigen::Matrix3Xd source(3, n), target(3, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    source.col(j) = p_Base[j];
    target.col(j) = x_Tracker[j];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(source, target, false);
  RigidTransform t;
  t.R_TrackerBase = T.topLeftCorner<3, 3>();
  t.p_TrackerBase_Tracker = T.topRightCorner<3, 1>();
  return t;
}

void CalibrationOptions::validate() const {
  if (!std::isfinite(loss_scale_m) || loss_scale_m <= 0.0) {
    throw InvalidInput("loss_scale_m: must be finite and > 0");
  }
  if (noise_m && (!std::isfinite(*noise_m) || *noise_m <= 0.0)) {
    throw InvalidInput("noise_m: must be finite and > 0");
  }
  if (!std::isfinite(holdout_fraction) || holdout_fraction < 0.0 || holdout_fraction >= 1.0) {
    throw InvalidInput("holdout_fraction: must be in [0, 1)");
  }
  if (max_iterations < 1) throw InvalidInput("max_iterations: must be >= 1");
  if (!fit_robot && !register_tracker) {
    throw InvalidInput("nothing to fit: the robot is held and the data are in the base frame");
  }
}

int freeParameterCount(const CalibrationOptions& options) {
  return static_cast<int>(freeSlots(heldSlots(options)).size());
}

std::vector<double> tipErrors(const RobotParameters& robot, const RigidTransform& base_in_tracker,
                              const std::vector<TipSample>& samples) {
  const std::vector<Eigen::Vector3d> predicted = predictedTrackerTips(robot, base_in_tracker, samples);
  std::vector<double> errors;
  for (std::size_t j = 0; j < samples.size(); ++j) {
    errors.push_back((predicted[j] - samples[j].x_tracker_m).norm());
  }
  return errors;
}

CalibrationResult calibrate(const RobotParameters& initial, const std::vector<TipSample>& samples,
                            const CalibrationOptions& o) {
  o.validate();
  initial.validate();
  checkSamples(samples);
  const std::vector<HeldSlot> held = heldSlots(o);
  const std::vector<int> free = freeSlots(held);
  CalibrationResult r;
  r.free_parameters = static_cast<int>(free.size());
  splitHoldout(samples.size(), o, r.fit_indices, r.holdout_indices);
  if (r.fit_indices.size() < free.size()) {
    throw InvalidInput(std::to_string(samples.size()) + " samples (" +
                       std::to_string(r.fit_indices.size()) + " fitted after the holdout) for " +
                       std::to_string(free.size()) + " free parameters: need at least one sample "
                       "per parameter (Sec. V-A used 50)");
  }
  const double unit_m = o.noise_m ? *o.noise_m : 1.0;
  const FitSetup setup{samples, r.fit_indices, held, o, unit_m};
  r.initialisation = initialise(initial, samples, r.fit_indices, o);
  Solved solved = solveFrom(setup, r.initialisation.robot, r.initialisation.base_in_tracker);
  if (o.register_tracker && o.fit_robot && o.fit_angles) {
    restartFromTrials(setup, initial, solved, r.initialisation);
  }
  CalibrationProblem& p = *solved.problem;
  const ceres::Solver::Summary& summary = solved.summary;
  r.iterations = static_cast<int>(summary.iterations.size());
  r.termination = summary.BriefReport();
  if (summary.termination_type == ceres::NO_CONVERGENCE) {
    r.warnings.push_back("the solver stopped at the iteration limit before converging");
  }

  const int dof = 3 * static_cast<int>(r.fit_indices.size()) - static_cast<int>(free.size());
  const double reduced_cost = 2.0 * summary.final_cost / std::max(dof, 1);
  r.residual_std_m = std::sqrt(reduced_cost) * unit_m;
  const Identifiability id = analyseJacobian(p, free);
  const std::vector<int> at_bound = slotsAtBound(p, free);
  const auto variances = physicalVariances(p, id, o.noise_m ? 1.0 : reduced_cost);

  r.robot = robotFromInternal(p.q, p.scales, initial);
  r.base_in_tracker = transformFromInternal(p.q, p.scales);
  try {
    r.robot.validate();
  } catch (const InvalidInput& e) {
    throw std::runtime_error(std::string("calibration produced an invalid robot: ") + e.what());
  }
  fillEstimates(r, p, free, held, variances,
                unreliableValues(id, at_bound, D_internal_physical(p.q, p.scales)));
  summariseErrors(r, samples);
  addDiagnostics(r, id, at_bound, variances.has_value(), o);
  for (std::string& w : limitWarnings(initial.limits, samples)) r.warnings.push_back(std::move(w));
  return r;
}

// ---- Synthetic data ----

double SyntheticRandom::uniform(double a, double b) {
  return a + (b - a) * (static_cast<double>(engine_() >> 11) * 0x1.0p-53);
}

double SyntheticRandom::normal() {
  const double u1 = 1.0 - uniform(0.0, 1.0);  // (0, 1]
  const double u2 = uniform(0.0, 1.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

Eigen::Vector3d SyntheticRandom::unitVector() {
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(normal(), normal(), normal());
  } while (v.norm() < 1e-9);
  return v.normalized();
}

void SyntheticDataOptions::validate(const RobotLimits& limits) const {
  if (random_samples < 0) throw InvalidInput("samples: must be >= 0");
  if (!std::isfinite(primary_pressure_kpa) || primary_pressure_kpa < 0.0) {
    throw InvalidInput("primary_pressure_kpa: must be finite and >= 0");
  }
  if (!std::isfinite(alpha) || alpha < limits.alpha_min || alpha > limits.alpha_max) {
    throw InvalidInput("alpha: must be within the robot's [alpha_min, alpha_max]");
  }
  if (!std::isfinite(noise_m) || noise_m < 0.0) throw InvalidInput("noise_m: must be finite and >= 0");
  if (outliers < 0 || outliers > random_samples) {
    throw InvalidInput("outliers: must be in [0, samples]");
  }
  if (!(outlier_min_m > 0.0) || !(outlier_max_m >= outlier_min_m) || !std::isfinite(outlier_max_m)) {
    throw InvalidInput("outlier_min_m, outlier_max_m: need 0 < min <= max");
  }
}

SyntheticData synthesizeTipSamples(const RobotParameters& truth, const RigidTransform& base_in_tracker,
                                   const SyntheticDataOptions& o) {
  o.validate(truth.limits);
  truth.validate();
  SyntheticRandom random(o.seed);
  SyntheticData data;
  const double p_max = truth.limits.max_pressure_kpa;
  auto commanded = [&] {  // like a set-point: whole Pa
    return std::round(random.uniform(0.0, p_max) * 1000.0) / 1000.0;
  };
  for (int j = 0; j < o.random_samples; ++j) {
    const double p1 = commanded(), p2 = commanded();
    data.samples.push_back({o.alpha, Pressures(p1, p2, commanded()), Eigen::Vector3d::Zero()});
  }
  if (o.primary_pressure_kpa > 0.0) {  // Sec. V-A: [P,0,0], [0,P,0], [0,0,P]
    for (int i = 0; i < kNumSpams; ++i) {
      data.samples.push_back({o.alpha, Pressures::Unit(i) * o.primary_pressure_kpa,
                              Eigen::Vector3d::Zero()});
    }
  }
  data.true_x_tracker_m = predictedTrackerTips(truth, base_in_tracker, data.samples);
  for (std::size_t j = 0; j < data.samples.size(); ++j) {
    data.samples[j].x_tracker_m = data.true_x_tracker_m[j] +
        o.noise_m * Eigen::Vector3d(random.normal(), random.normal(), random.normal());
  }
  std::vector<std::size_t> order(o.random_samples);
  std::iota(order.begin(), order.end(), 0);
  for (int k = 0; k < o.outliers; ++k) {  // partial Fisher-Yates: distinct random samples
    const auto pick = k + static_cast<std::size_t>(random.uniform(0.0, static_cast<double>(o.random_samples - k)));
    std::swap(order[k], order[std::min<std::size_t>(pick, o.random_samples - 1)]);
    const std::size_t j = order[k];
    data.samples[j].x_tracker_m += random.uniform(o.outlier_min_m, o.outlier_max_m) * random.unitVector();
    data.outlier_indices.push_back(j);
  }
  std::sort(data.outlier_indices.begin(), data.outlier_indices.end());
  return data;
}

}  // namespace vine
