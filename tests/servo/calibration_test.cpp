// The start-up Jacobian calibration (Eqs. 45-47): recovers a known Jacobian from a simulated
// linear plant (first-order pressures, feature noise, optionally sPAM hysteresis: a play
// between the chamber pressure and the pressure that acts, closing at zero gauge), stays
// within [0, p_max] from the straight robot, grows a stroke that is too small for the noise
// or inside the play, and refuses a dead plant, a lost target, a feature that never settles,
// repeats or up and return strokes that disagree, near-degenerate and not positively spanning
// columns, each with a sentence. And the persisted record.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "support/test_helpers.hpp"
#include "vine/demand.hpp"
#include "vine/servo/jacobian_calibration.hpp"

namespace vine::servo {
namespace {

constexpr std::int64_t kFrameUs = 33333;

ImageJacobian columnsAt(double a0_deg, double a1_deg, double a2_deg, double gain) {
  ImageJacobian J;
  const double angles[3] = {a0_deg, a1_deg, a2_deg};
  for (int i = 0; i < 3; ++i) {
    const double a = angles[i] * M_PI / 180;
    J.col(i) = gain * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  return J;
}

struct LinearPlant {
  ImageJacobian J;
  Eigen::Vector2d s0 = Eigen::Vector2d(0.02, -0.01);
  double noise = 0.002;
  double tau_s = 1.0 / (2 * M_PI * 0.5);
  Eigen::Vector2d drift_per_s = Eigen::Vector2d::Zero();
  bool visible = true;
  double view_radius = 1e9;              // the tracker sees the target only while |s| is below this
  double hidden_from_s = -1.0, hidden_to_s = -1.0;  // and not in this interval (run time)
  double play_kpa = 0.0;  // hysteresis: full width of the play (as the simulator's)
  // A body that sticks (static friction on what it rests on): below stuck_below_kpa, sPAM
  // stuck_spam's pressure moves the feature stuck_fraction as much as above it.
  int stuck_spam = -1;
  double stuck_below_kpa = 0.0, stuck_fraction = 1.0;
  Eigen::Vector2d feature(const ImageJacobian& J_now, Pressures acting) const {
    if (stuck_spam >= 0) {
      double& p = acting[stuck_spam];
      p = p <= stuck_below_kpa ? stuck_fraction * p : stuck_fraction * stuck_below_kpa + (p - stuck_below_kpa);
    }
    return s0 + J_now * acting;
  }
  // J becomes J * gain_after once the calibrator has settled this many levels (-1: never).
  int change_after_levels = -1;
  double gain_after = 1.0;
};

struct CalibrationRun {
  JacobianCalibrator calibrator;
  double duration_s = 0.0;
  double max_setpoint = 0.0, min_setpoint = 0.0;
};

// The pressure that acts (sets the stiffness) follows the chamber's through a play of full
// width w that closes at zero gauge: band [max(0, p - w/2), p + min(w/2, p)].
Pressures throughPlay(const Pressures& acting, const Pressures& chamber, double play_kpa) {
  Pressures out;
  for (int i = 0; i < 3; ++i) {
    const double p = std::max(0.0, chamber[i]), half = 0.5 * play_kpa;
    out[i] = std::clamp(acting[i], std::max(0.0, p - half), p + std::min(half, p));
  }
  return out;
}

CalibrationRun calibrate(LinearPlant plant, const CalibrationOptions& options = {},
                         double max_s = 200.0,
                         const StrokePlan& plan = pressureLimitedPlan(13.8)) {
  CalibrationRun run{JacobianCalibrator(options, 13.8)};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  Pressures p = Pressures::Zero(), acting = Pressures::Zero();
  std::int64_t now = 5000000;
  run.calibrator.start(now, 0.8, plan);
  for (int k = 0; k < max_s * 30 && run.calibrator.phase() == CalibrationPhase::kRunning; ++k) {
    const double t_s = 1e-6 * now;
    const bool changed = plant.change_after_levels >= 0 && run.calibrator.levelIndex() >= plant.change_after_levels;
    const ImageJacobian J = changed ? (plant.gain_after * plant.J).eval() : plant.J;
    TimedFeature frame{now, plant.feature(J, acting) + plant.drift_per_s * t_s +
                                plant.noise * Eigen::Vector2d(normal(rng), normal(rng))};
    const double run_s = 1e-6 * (now - 5000000);
    const bool seen = plant.visible && frame.s.norm() < plant.view_radius &&
                      !(run_s >= plant.hidden_from_s && run_s < plant.hidden_to_s);
    const Pressures& setpoint = run.calibrator.step(now, seen ? &frame : nullptr);
    run.max_setpoint = std::max(run.max_setpoint, setpoint.maxCoeff());
    run.min_setpoint = std::min(run.min_setpoint, setpoint.minCoeff());
    p = setpoint + (p - setpoint) * std::exp(-1.0 / 30 / plant.tau_s);
    acting = throughPlay(acting, p, plant.play_kpa);
    now += kFrameUs;
    run.duration_s = 1e-6 * (now - 5000000);
  }
  return run;
}

std::string sentenceOf(const CalibrationRun& run) { return run.calibrator.failureSentence(); }

// The largest column error relative to the column: |J_hat_i - J_i| / |J_i|.
double worstColumnError(const ImageJacobian& J_hat, const ImageJacobian& J) {
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) worst = std::max(worst, (J_hat.col(i) - J.col(i)).norm() / J.col(i).norm());
  return worst;
}

TEST(JacobianCalibration, RecoversAKnownJacobianWithFeatureNoise) {
  LinearPlant plant;
  plant.J = columnsAt(95, 200, 335, 0.35);  // [1/kPa]: 0.5 kPa ~ 10 deg
  CalibrationOptions options;
  const CalibrationRun run = calibrate(plant, options);
  ASSERT_EQ(run.calibrator.phase(), CalibrationPhase::kDone)
      << calibrationFailureText(run.calibrator.failure());
  const CalibratedJacobian& result = run.calibrator.result();
  // Settled to |s_dot| < 0.02/s with tau = 0.32 s leaves <= ~3% of each stroke unfinished.
  EXPECT_MATRIX_NEAR(result.D_p_s, plant.J, 0.04 * plant.J.col(0).norm());
  EXPECT_NEAR(result.feature_noise, plant.noise, 0.25 * plant.noise);
  EXPECT_MATRIX_NEAR(result.s0, plant.s0, 3 * plant.noise);
  EXPECT_DOUBLE_EQ(result.alpha, 0.8);
  EXPECT_MATRIX_NEAR(result.pressures_kpa, Pressures::Zero(), 0.0);
  EXPECT_EQ(result.strokes_per_spam, options.strokes_per_spam);
  EXPECT_GE(run.min_setpoint, 0.0);
  EXPECT_LE(run.max_setpoint, 2.0 * options.delta_kpa);  // the stroke top, large enough already
  EXPECT_MATRIX_NEAR(run.calibrator.setpoint(), Pressures::Zero(), 0.0);  // ends straight
  std::printf("calibration took %.1f s (simulated); |J_hat - J| / |J| = %.3f\n", run.duration_s,
              (result.D_p_s - plant.J).norm() / plant.J.norm());
}

TEST(JacobianCalibration, MoreStrokesAverageTheNoise) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.noise = 0.01;
  plant.tau_s = 0.02;  // fast pressures: what remains is the noise
  CalibrationOptions one, six;
  one.strokes_per_spam = 1;
  six.strokes_per_spam = 6;
  one.settle_speed_per_s = six.settle_speed_per_s = 0.2;  // noisy: a looser settle test
  const CalibrationRun a = calibrate(plant, one), b = calibrate(plant, six);
  ASSERT_EQ(a.calibrator.phase(), CalibrationPhase::kDone);
  ASSERT_EQ(b.calibrator.phase(), CalibrationPhase::kDone);
  const double error_one = (a.calibrator.result().D_p_s - plant.J).norm();
  const double error_six = (b.calibrator.result().D_p_s - plant.J).norm();
  EXPECT_LT(error_six, error_one);
}

// Hysteresis (Sec. IV-D with a real sPAM): strokes 0 -> delta -> 0 lose half the play on
// every up-stroke (0.5 kPa against 0.4 kPa of play read 60 % of J, 0.8 kPa of play 20 %).
// Approached from below through a pre-load, every stroke moves the acting pressure by the
// full stroke: J within 5 %, and the pre-load's own response shows the play.
TEST(JacobianCalibration, RecoversTheJacobianThroughHysteresis) {
  for (double play_kpa : {0.4, 0.8}) {
    LinearPlant plant;
    plant.J = columnsAt(95, 200, 335, 0.35);
    plant.play_kpa = play_kpa;
    const CalibrationRun run = calibrate(plant);
    ASSERT_EQ(run.calibrator.phase(), CalibrationPhase::kDone) << sentenceOf(run);
    const double error = worstColumnError(run.calibrator.result().D_p_s, plant.J);
    EXPECT_LT(error, 0.05) << "play " << play_kpa << " kPa";
    const CalibrationDiagnostics& d = run.calibrator.diagnostics();
    for (int i = 0; i < 3; ++i) {
      // The pre-load d from 0 moves the acting pressure by d - w/2 (when past the play).
      const double stroke = d.stroke_kpa[i];
      EXPECT_NEAR(d.preload_response[i], (stroke - 0.5 * play_kpa) / stroke, 0.08) << i;
      EXPECT_LT(d.repeat_disagreement[i], 0.1);
      EXPECT_LT(d.up_return_disagreement[i], 0.1);
    }
    std::printf("play %.1f kPa: strokes %.2f %.2f %.2f kPa, worst column error %.3f\n", play_kpa,
                d.stroke_kpa[0], d.stroke_kpa[1], d.stroke_kpa[2], error);
  }
}

// A pre-load inside the play (w/2 = 0.6 kPa > delta = 0.5 kPa) moves nothing: the stroke
// grows (through a dip back to 0) until the pre-load clears the play, then J is right.
TEST(JacobianCalibration, GrowsAStrokeWhosePreloadIsInsideThePlay) {
  LinearPlant plant;
  plant.J = columnsAt(95, 200, 335, 0.35);
  plant.play_kpa = 1.2;
  const CalibrationRun run = calibrate(plant);
  ASSERT_EQ(run.calibrator.phase(), CalibrationPhase::kDone) << sentenceOf(run);
  EXPECT_LT(worstColumnError(run.calibrator.result().D_p_s, plant.J), 0.05);
  const CalibrationDiagnostics& d = run.calibrator.diagnostics();
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(d.tries[i], 2) << i;
    EXPECT_GT(d.stroke_kpa[i], 0.6) << i;
    EXPECT_GE(d.preload_response[i], CalibrationOptions{}.min_preload_response) << i;
  }
}

// A compliant robot whose bend bound (the model's max_bend_deg) is a level inside the play
// (0.3 kPa against w/2 = 0.35 kPa): the strokes move the feature far less than the model
// predicts there, so the robot bends less than the bound, which doubles until the pre-loads
// clear the play; then J is right, and no level passed twice the play.
TEST(JacobianCalibration, DoublesABendBoundInsideThePlay) {
  LinearPlant plant;
  plant.J = columnsAt(95, 200, 335, 0.35);
  plant.play_kpa = 0.7;
  StrokePlan plan = pressureLimitedPlan(13.8);
  plan.max_level_kpa = {0.3, 0.3, 0.3};
  plan.bend_limited = {true, true, true};
  for (int i = 0; i < 3; ++i) plan.response_per_kpa[i] = plant.J.col(i).norm();
  const CalibrationRun run = calibrate(plant, {}, 200.0, plan);
  ASSERT_EQ(run.calibrator.phase(), CalibrationPhase::kDone) << sentenceOf(run);
  EXPECT_LT(worstColumnError(run.calibrator.result().D_p_s, plant.J), 0.05);
  const CalibrationDiagnostics& d = run.calibrator.diagnostics();
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(d.bend_bound_doublings[i], 1) << i;
    EXPECT_GE(d.preload_response[i], CalibrationOptions{}.min_preload_response) << i;
  }
  EXPECT_LE(run.max_setpoint, 2.0 * plant.play_kpa);
}

// The stroke is chosen from what is measured: a weak response against the noise at rest
// makes the strokes grow until each up-stroke is min_response_to_noise x the noise.
TEST(JacobianCalibration, GrowsTheStrokeUntilTheResponseIsWellAboveTheNoise) {
  LinearPlant plant;
  plant.J = columnsAt(95, 200, 335, 0.02);  // 0.5 kPa moves the feature by 0.01 = 5 x noise
  const CalibrationRun run = calibrate(plant);
  ASSERT_EQ(run.calibrator.phase(), CalibrationPhase::kDone) << sentenceOf(run);
  const CalibrationDiagnostics& d = run.calibrator.diagnostics();
  const double noise = d.noise_at_rest;
  EXPECT_NEAR(noise, plant.noise, 0.35 * plant.noise);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(run.calibrator.result().D_p_s.col(i).norm() * d.stroke_kpa[i], 10.0 * noise) << i;
    EXPECT_GT(d.stroke_kpa[i], 0.5) << i;
  }
  EXPECT_LT(worstColumnError(run.calibrator.result().D_p_s, plant.J), 0.1);
}

// ... but never past the largest level the plan allows (pressure limit, bend limit): there it
// refuses, saying which sPAM, the stroke and the limit.
TEST(JacobianCalibration, RefusesAResponseBelowTheNoiseAtTheLargestStroke) {
  LinearPlant plant;
  plant.J = columnsAt(95, 200, 335, 0.02);
  StrokePlan plan = pressureLimitedPlan(13.8);
  plan.max_level_kpa = {1.2, 1.2, 1.2};
  plan.bend_limited = {true, true, true};
  const CalibrationRun run = calibrate(plant, {}, 200.0, plan);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kResponseBelowNoise);
  EXPECT_EQ(run.calibrator.failedSpam(), 0);
  EXPECT_LE(run.max_setpoint, 1.2);
  EXPECT_NE(sentenceOf(run).find("sPAM 1's largest stroke (0.60 to 1.20 kPa, set by calibration.max_bend_deg)"),
            std::string::npos) << sentenceOf(run);
}

// The model's plan: the first stroke from the predicted response and the noise, the largest
// level where the model bends by max_bend_deg (at a short robot, the pressure limit).
TEST(JacobianCalibration, PlanFromTheModelBoundsTheBendAndSeedsTheStroke) {
  const KinematicsModel model(RobotParameters::paperDefault());
  CalibrationOptions options;
  const StrokePlan full = planStrokes(model, 1.0, options, 13.8);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(full.bend_limited[i]);
    Pressures p = Pressures::Zero();
    p[i] = full.max_level_kpa[i];
    const double bend_deg = std::acos(model.tipPose(1.0, p).R_BaseTip(2, 2)) * 180.0 / M_PI;
    EXPECT_NEAR(bend_deg, options.max_bend_deg, 1e-6);
    EXPECT_GT(full.response_per_kpa[i], 0.0);
  }
  const StrokePlan half = planStrokes(model, 0.5, options, 13.8);
  EXPECT_GT(half.max_level_kpa[0], 1.5 * full.max_level_kpa[0]);  // a shorter robot bends less per kPa
  EXPECT_LT(half.response_per_kpa[0], full.response_per_kpa[0]);
  const StrokePlan tiny = planStrokes(model, 0.05, options, 13.8);
  EXPECT_FALSE(tiny.bend_limited[0]);
  EXPECT_DOUBLE_EQ(tiny.max_level_kpa[0], 13.8);
}

// Repeats must agree: a plant whose response halves after the first repetition (the robot,
// the camera or the target moved) is refused, naming the sPAM and the disagreement.
TEST(JacobianCalibration, RefusesRepeatsThatDisagree) {
  LinearPlant plant;
  plant.J = columnsAt(95, 200, 335, 0.35);
  plant.play_kpa = 0.4;
  plant.change_after_levels = 7;  // rest + the first repetition's six levels
  plant.gain_after = 0.5;
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kRepeatsDisagree) << sentenceOf(run);
  EXPECT_EQ(run.calibrator.failedSpam(), 0);
  EXPECT_NE(sentenceOf(run).find("sPAM 1's repeated strokes differ by"), std::string::npos) << sentenceOf(run);
  EXPECT_MATRIX_NEAR(run.calibrator.setpoint(), Pressures::Zero(), 0.0);
  plant.change_after_levels = -1;
  EXPECT_EQ(calibrate(plant).calibrator.phase(), CalibrationPhase::kDone);
}

// Up and return strokes must agree: a slow drift (below the settle threshold, as growth that
// is not held) shifts every return against its up-stroke; refused with a sentence.
TEST(JacobianCalibration, RefusesUpAndReturnStrokesThatDisagree) {
  LinearPlant plant;
  plant.J = columnsAt(95, 200, 335, 0.35);
  plant.noise = 0.0005;
  plant.drift_per_s = Eigen::Vector2d(0.006, 0.0);
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kUpReturnDisagree) << sentenceOf(run);
  EXPECT_NE(sentenceOf(run).find("up and return strokes differ by"), std::string::npos) << sentenceOf(run);
  plant.drift_per_s.setZero();
  EXPECT_EQ(calibrate(plant).calibrator.phase(), CalibrationPhase::kDone);
}

// A body resting on a table: sPAM 2 moves the feature at 15 % for the first 1.5 kPa, then
// fully (it broke loose). The first strokes (0.5 to 1.0 kPa) read a column 15 % of the others,
// below min_column_ratio: that stroke grows and every stroke is measured again, past the
// sticking, and the column is right. (Before: refused as a weak actuator.)
TEST(JacobianCalibration, GrowsTheStrokeOfAColumnWeakenedBySticking) {
  LinearPlant plant;
  plant.J = columnsAt(95, 200, 335, 0.35);
  plant.stuck_spam = 1;
  plant.stuck_below_kpa = 1.5;
  plant.stuck_fraction = 0.15;
  const CalibrationRun run = calibrate(plant);
  ASSERT_EQ(run.calibrator.phase(), CalibrationPhase::kDone) << sentenceOf(run);
  const CalibrationDiagnostics& d = run.calibrator.diagnostics();
  EXPECT_GE(d.tries[1], 3);
  EXPECT_GE(d.stroke_kpa[1], 1.5);
  EXPECT_DOUBLE_EQ(d.stroke_kpa[0], CalibrationOptions{}.delta_kpa);
  EXPECT_LT(worstColumnError(run.calibrator.result().D_p_s, plant.J), 0.1);
}

TEST(JacobianCalibration, RefusesADeadPlant) {
  LinearPlant plant;
  plant.J = ImageJacobian::Zero();
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.phase(), CalibrationPhase::kFailed);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kResponseBelowNoise);
  EXPECT_EQ(run.calibrator.failedSpam(), 0);
  EXPECT_MATRIX_NEAR(run.calibrator.setpoint(), Pressures::Zero(), 0.0);
  EXPECT_LE(run.max_setpoint, 13.8);
  EXPECT_NE(sentenceOf(run).find("set by limits.max_pressure_kpa"), std::string::npos) << sentenceOf(run);
}

TEST(JacobianCalibration, RefusesOneDeadSpam) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.J.col(2).setZero();
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kResponseBelowNoise);
  EXPECT_EQ(run.calibrator.failedSpam(), 2);
  EXPECT_EQ(sentenceOf(run).rfind("sPAM 3's largest stroke", 0), 0u) << sentenceOf(run);
}

TEST(JacobianCalibration, RefusesWhenTheTargetIsLost) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.visible = false;  // never seen: a loss after target_lost_timeout_s, then the wait
  CalibrationOptions options;
  const CalibrationRun run = calibrate(plant, options);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kTargetLost);
  EXPECT_NEAR(run.duration_s, options.target_lost_timeout_s + options.reacquire_timeout_s, 0.1);
}

// A target hidden for 1.5 s in the middle of the strokes (vine evaluate 0057 was refused):
// back to straight, wait, and measure every level again.
TEST(JacobianCalibration, WaitsForAHiddenTargetAndMeasuresAgain) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.hidden_from_s = 4.0;
  plant.hidden_to_s = 5.5;
  const CalibrationRun run = calibrate(plant);
  ASSERT_EQ(run.calibrator.phase(), CalibrationPhase::kDone) << sentenceOf(run);
  EXPECT_EQ(run.calibrator.diagnostics().target_losses, 1);
  EXPECT_LT(worstColumnError(run.calibrator.result().D_p_s, plant.J), 0.1);
  EXPECT_GE(run.min_setpoint, 0.0);
}

// A near target at the edge of the view: the model's first strokes carry it out (|s| past
// the view radius at the stroke tops). The sPAMs' levels are halved where it was lost and
// the calibration succeeds with smaller strokes still well above the noise (vine evaluate
// 0004, 0010, ... refused "the target was not seen for 0.50 s" before).
TEST(JacobianCalibration, AStrokeThatCarriesTheTargetOutOfViewIsHalved) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.s0 = Eigen::Vector2d(0.0, 0.0);
  plant.view_radius = 0.25;        // 2 x 0.5 kPa x 0.35 = 0.35 at a stroke top: out of view
  const CalibrationRun run = calibrate(plant);
  ASSERT_EQ(run.calibrator.phase(), CalibrationPhase::kDone) << sentenceOf(run);
  const CalibrationDiagnostics& d = run.calibrator.diagnostics();
  EXPECT_GE(d.target_losses, 1);
  EXPECT_TRUE(d.view_limited[0] || d.view_limited[1] || d.view_limited[2]);
  EXPECT_LT(2.0 * d.stroke_kpa.maxCoeff() * 0.35, 0.25);  // every stroke top keeps it in view
  EXPECT_LT(worstColumnError(run.calibrator.result().D_p_s, plant.J), 0.1);
}

TEST(JacobianCalibration, RefusesATargetNotSeenAgainAfterALoss) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.hidden_from_s = 4.0;
  plant.hidden_to_s = 1e9;
  CalibrationOptions options;
  const CalibrationRun run = calibrate(plant, options);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kTargetLost);
  EXPECT_NE(sentenceOf(run).find("calibration.reacquire_timeout_s"), std::string::npos) << sentenceOf(run);
  EXPECT_NEAR(run.duration_s, 4.0 + options.target_lost_timeout_s + options.reacquire_timeout_s, 0.2);
  EXPECT_EQ(run.calibrator.setpoint(), Pressures::Zero());
}

TEST(JacobianCalibration, RefusesATargetLostTooOften) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.s0 = Eigen::Vector2d(0.0, 0.0);
  plant.view_radius = 0.25;
  CalibrationOptions options;
  options.max_target_losses = 0;  // the first loss refuses
  const CalibrationRun run = calibrate(plant, options);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kTargetLost);
  EXPECT_NE(sentenceOf(run).find("calibration.max_target_losses"), std::string::npos) << sentenceOf(run);
}

TEST(JacobianCalibration, RefusesAFeatureThatNeverSettles) {
  LinearPlant plant;
  plant.J = columnsAt(90, 210, 330, 0.35);
  plant.drift_per_s = Eigen::Vector2d(0.05, 0.0);  // faster than the settle threshold
  CalibrationOptions options;
  const CalibrationRun run = calibrate(plant, options);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kDidNotSettle);
  EXPECT_NEAR(run.duration_s, options.settle_timeout_s, 0.1);
}

TEST(JacobianCalibration, RefusesNearDegenerateColumns) {
  LinearPlant plant;
  plant.J = columnsAt(90, 92, 270, 0.35);  // all on one line: cannot steer sideways
  plant.J.col(1) *= 0.5;
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kDegenerateColumns);
}

TEST(JacobianCalibration, RefusesColumnsThatDoNotPositivelySpan) {
  LinearPlant plant;
  plant.J = columnsAt(0, 60, 120, 0.35);  // nothing pulls toward -y
  const CalibrationRun run = calibrate(plant);
  EXPECT_EQ(run.calibrator.failure(), CalibrationFailure::kNotPositivelySpanning);
  CalibrationOptions lenient;
  lenient.require_positive_span = false;
  EXPECT_EQ(calibrate(plant, lenient).calibrator.phase(), CalibrationPhase::kDone);
}

TEST(JacobianCalibration, OptionsNameTheField) {
  CalibrationOptions options;
  options.delta_kpa = 20.0;
  EXPECT_THROW(options.validate(13.8), InvalidInput);
  options = {};
  options.max_bend_deg = 0.0;
  EXPECT_THROW(options.validate(13.8), InvalidInput);
  options = {};
  options.retry_after_growth_alpha = -0.1;
  EXPECT_THROW(options.validate(13.8), InvalidInput);
  // The keys of a lost target and of the retry at once, each named.
  const auto expectNamed = [](const CalibrationOptions& bad, const std::string& key) {
    try {
      bad.validate(13.8);
      ADD_FAILURE() << key;
    } catch (const InvalidInput& e) {
      EXPECT_EQ(std::string(e.what()).rfind(key + ":", 0), 0u) << e.what();
    }
  };
  options = {};
  options.reacquire_timeout_s = 0.0;
  expectNamed(options, "calibration.reacquire_timeout_s");
  options = {};
  options.max_target_losses = -1;
  expectNamed(options, "calibration.max_target_losses");
  options = {};
  options.retries_at_once = 11;
  expectNamed(options, "calibration.retries_at_once");
  options = {};
  options.window_samples = 2;
  try {
    options.validate(13.8);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("calibration.window_samples:", 0), 0u) << e.what();
  }
}

TEST(JacobianCalibration, RecordRoundTripAndChecks) {
  CalibratedJacobian c;
  c.D_p_s = columnsAt(90, 210, 330, 0.3);
  c.alpha = 0.6;
  c.pressures_kpa = Pressures(0, 0.1, 0);
  c.utime_us = 123456789;
  c.s0 = Eigen::Vector2d(0.01, 0.02);
  c.feature_noise = 0.001;
  c.delta_kpa = 0.5;
  c.strokes_per_spam = 2;
  c.gravity_Cam = Eigen::Vector3d(0, 9.81, 0.1);
  const CalibratedJacobian back = fromRecord(toRecord(c));
  EXPECT_MATRIX_NEAR(back.D_p_s, c.D_p_s, 0.0);
  EXPECT_EQ(back.alpha, c.alpha);
  EXPECT_EQ(back.utime_us, c.utime_us);
  EXPECT_MATRIX_NEAR(*back.gravity_Cam, *c.gravity_Cam, 0.0);
  JacobianCalibrationRecord bad = toRecord(c);
  bad.image_jacobian_y_per_kpa[2] = std::nan("");
  try {
    fromRecord(bad);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("image_jacobian_per_kpa.y[2]:", 0), 0u) << e.what();
  }
  bad = toRecord(c);
  bad.alpha = 0.0;
  EXPECT_THROW(fromRecord(bad), InvalidInput);
  bad = toRecord(c);
  bad.image_jacobian_y_per_kpa = bad.image_jacobian_x_per_kpa;  // rank 1
  EXPECT_THROW(fromRecord(bad), InvalidInput);
}

}  // namespace
}  // namespace vine::servo
