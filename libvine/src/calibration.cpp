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
#include "vine/random.hpp"
#include "vine/reduced_equilibrium.hpp"

#include "calibration/internal.hpp"
#include "calibration/residual.hpp"

namespace vine {
namespace calibration_internal {
namespace {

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

}  // namespace
}  // namespace calibration_internal

using namespace calibration_internal;  // the pieces of the fit (calibration/internal.hpp)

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

}  // namespace vine
