// The start-up calibration (Sec. IV-D) on the whole system in lockstep, against the
// simulator's truth: the true robot's image Jacobian at the calibration pose by finite
// differences on the simulator (a fresh simulator of the scenario at the start length with
// the pressures set, the target's normalised image in the camera frame), compared column by
// column with what the servo calibrated: within 15 % in norm and 10 degrees in direction.
//   Fig. 19 with the scenario's hysteresis (0.4 kPa of play) and without it.
//   An ordinary set-up (alpha 0.2, a marker 13 cm beyond the tip, a true robot 5-25 % off the
//   model): accepted, and within the same bounds.
//   Growth: held by the servo's own growth command while it strokes, even when the scenario's
//   operator grows the robot from the start; a refused calibration (a dead sPAM) never
//   releases it, says why on VINE_JACOBIAN_CALIBRATION, in the status and in the summary,
//   and the servo tries again after the operator has grown the robot.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "vine/bus/typed_channel.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/nodes/lockstep_system.hpp"
#include "vine/sim/simulator.hpp"

namespace vine::nodes {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

sim::Scenario shipped(const std::string& name) {
  return sim::loadScenarioYaml(VINE_SOURCE_DIR "/config/scenarios/" + name + ".yaml");
}

LockstepOptions shippedOptions(const sim::Scenario& scenario) {
  LockstepOptions options;
  options.servo = io::loadServoYaml(VINE_SOURCE_DIR "/config/servo.yaml", scenario.robot);
  options.record = false;
  return options;
}

// The target's normalised image with the true robot at the scenario's start length and these
// (acting) pressures: the simulator solves the shape at construction.
Eigen::Vector2d trueFeatureAt(const sim::Scenario& scenario, const Pressures& p_kpa) {
  sim::Scenario s = scenario;
  s.initial_spam_pressures_kpa = p_kpa;
  sim::Simulator simulator(s);
  return simulator.targetTruth(0).normalised_xy;
}

// One-sided differences from the straight robot (no pressure can go below 0).
servo::ImageJacobian trueImageJacobian(const sim::Scenario& scenario, double step_kpa = 0.02) {
  const Eigen::Vector2d s0 = trueFeatureAt(scenario, Pressures::Zero());
  servo::ImageJacobian J;
  for (int i = 0; i < 3; ++i) {
    Pressures p = Pressures::Zero();
    p[i] = step_kpa;
    J.col(i) = (trueFeatureAt(scenario, p) - s0) / step_kpa;
  }
  return J;
}

struct ColumnErrors {
  double worst_norm_error = 0.0;  // max_i | |J_hat_i| / |J_i| - 1 |
  double worst_angle_deg = 0.0;   // max_i angle(J_hat_i, J_i)
};

ColumnErrors compareColumns(const servo::ImageJacobian& calibrated, const servo::ImageJacobian& truth,
                            const std::string& label) {
  ColumnErrors e;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d a = calibrated.col(i), b = truth.col(i);
    const double ratio = a.norm() / b.norm();
    const double angle_deg = std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0)) * kRadToDeg;
    e.worst_norm_error = std::max(e.worst_norm_error, std::abs(ratio - 1.0));
    e.worst_angle_deg = std::max(e.worst_angle_deg, angle_deg);
    std::printf("%s: sPAM %d |J_hat| %.4f |J_true| %.4f (ratio %.3f), direction off by %.1f deg\n", label.c_str(),
                i + 1, a.norm(), b.norm(), ratio, angle_deg);
  }
  return e;
}

// Runs the start-up calibration (the scenario's duration shortened: only the calibration
// matters here) and compares it with the truth.
void expectCalibrationMatchesTheTruth(sim::Scenario scenario, const std::string& label) {
  scenario.duration_s = 0.1;
  LockstepSystem system(scenario, shippedOptions(scenario));
  const RunSummary summary = system.run();
  ASSERT_TRUE(summary.calibration_ok) << summary.calibration_failure;
  EXPECT_EQ(summary.calibration_attempts, 1);
  const ColumnErrors e = compareColumns(summary.calibrated_jacobian, trueImageJacobian(scenario), label);
  std::printf("%s: calibration %.1f s, worst norm error %.1f %%, worst direction %.1f deg\n", label.c_str(),
              summary.calibration_s, 100.0 * e.worst_norm_error, e.worst_angle_deg);
  EXPECT_LT(e.worst_norm_error, 0.15) << label;
  EXPECT_LT(e.worst_angle_deg, 10.0) << label;
}

TEST(CalibrationLockstep, Fig19WithHysteresisMatchesTheTrueJacobian) {
  sim::Scenario scenario = shipped("fig19_grow_to_light");
  ASSERT_TRUE(scenario.effects.hysteresis);
  expectCalibrationMatchesTheTruth(scenario, "fig19 hysteresis on");
}

TEST(CalibrationLockstep, Fig19WithoutHysteresisMatchesTheTrueJacobian) {
  sim::Scenario scenario = shipped("fig19_grow_to_light");
  scenario.effects.hysteresis = false;
  expectCalibrationMatchesTheTruth(scenario, "fig19 hysteresis off");
}

TEST(CalibrationLockstep, OrdinarySetUpIsAcceptedAndMatchesTheTrueJacobian) {
  expectCalibrationMatchesTheTruth(shipped("ordinary_marker_setup"), "ordinary set-up");
}

// A true robot around the controller's model as `vine evaluate` draws them (each stiffness
// +-20 %, sPAM angles +-8 deg, equilibrium lengths +-2 %), a start length alpha 0.15-0.7 and
// one target 5-30 degrees off the axis, 0.1-0.6 m beyond the tip (a light, or a marker for odd
// seeds), on Fig. 19's scene without its stand; gravity, tip mass, saturation, hysteresis on.
sim::Scenario randomSetUp(std::uint64_t seed) {
  sim::Scenario s = shipped("fig19_grow_to_light");
  std::mt19937_64 rng(seed);
  const auto uniform = [&](double low, double high) { return std::uniform_real_distribution<double>(low, high)(rng); };
  RobotParameters& truth = s.truth;
  truth = s.robot;
  truth.backbone.axial_stiffness_n_per_m *= uniform(0.8, 1.2);
  truth.backbone.bending_stiffness_nm_per_rad *= uniform(0.8, 1.2);
  const double length_scale = uniform(0.98, 1.02);
  truth.backbone.equilibrium_length_m *= length_scale;
  for (SpamParameters& spam : truth.spams) {
    spam.stiffness_per_kpa_n_per_m *= uniform(0.8, 1.2);
    spam.angle_rad += uniform(-8.0, 8.0) / kRadToDeg;
    spam.equilibrium_length_m *= length_scale * uniform(0.98, 1.02);
  }
  s.growth.initial_alpha = uniform(0.15, 0.7);
  s.seed = seed;
  const double off_axis = uniform(5.0, 30.0) / kRadToDeg, azimuth = uniform(0.0, 2.0 * M_PI);
  const double distance_m = uniform(0.1, 0.6);
  const Eigen::Vector3d tip(0.0, 0.0, s.growth.initial_alpha * truth.backbone.equilibrium_length_m);
  sim::TargetSpec& target = s.targets.at(0);
  target.position_m = tip + distance_m * Eigen::Vector3d(std::sin(off_axis) * std::cos(azimuth),
                                                         std::sin(off_axis) * std::sin(azimuth), std::cos(off_axis));
  target.light.position_m = target.position_m;
  if (seed % 2 == 1) {
    target.kind = sim::TargetKind::kMarker;
    target.marker.position_m = target.position_m;
    target.marker.radius_m = 0.02;
  }
  s.scene.boxes.clear();
  s.effects = sim::Effects{true, true, true, true};
  return s;
}

// Measured, not a pass/fail gate (the eval helper's `vine evaluate` runs the 200-run sweep):
// acceptance and accuracy over a handful of random set-ups. Run with
// --gtest_also_run_disabled_tests --gtest_filter='*RandomSetUps*' (VINE_CALIBRATION_SEEDS=N).
TEST(CalibrationLockstep, DISABLED_RandomSetUps) {
  const char* seeds_env = std::getenv("VINE_CALIBRATION_SEEDS");
  const int seeds = seeds_env ? std::atoi(seeds_env) : 8;
  int accepted = 0, within = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    sim::Scenario scenario = randomSetUp(static_cast<std::uint64_t>(seed));
    scenario.duration_s = 0.1;
    LockstepSystem system(scenario, shippedOptions(scenario));
    const RunSummary summary = system.run();
    const Eigen::Vector3d tip(0.0, 0.0, scenario.growth.initial_alpha * scenario.truth.backbone.equilibrium_length_m);
    const Eigen::Vector3d to_target = scenario.targets[0].position_m - tip;
    std::printf("seed %d: alpha %.2f, %s %.2f m beyond the tip, %.1f deg off the axis: ", seed,
                scenario.growth.initial_alpha, scenario.targets[0].kind == sim::TargetKind::kMarker ? "marker" : "light",
                to_target.norm(), std::acos(to_target.normalized().z()) * kRadToDeg);
    if (!summary.calibration_ok) {
      std::printf("refused: %s\n", summary.calibration_failure.c_str());
      continue;
    }
    ++accepted;
    const ColumnErrors e =
        compareColumns(summary.calibrated_jacobian, trueImageJacobian(scenario), "  seed " + std::to_string(seed));
    within += e.worst_norm_error < 0.15 && e.worst_angle_deg < 10.0;
    std::printf("accepted in %.1f s, worst norm error %.1f %%, worst direction %.1f deg\n", summary.calibration_s,
                100.0 * e.worst_norm_error, e.worst_angle_deg);
  }
  std::printf("accepted %d of %d; within 15 %% and 10 deg of the truth: %d\n", accepted, seeds, within);
}

// What one run saw of growth and of the calibration's messages.
struct GrowthWatch {
  explicit GrowthWatch(LockstepSystem& system)
      : calibrations(system.bus(), bus::channels::kJacobianCalibration,
                     [this](const vine_lcm::jacobian_calibration_t& c) { outcomes.push_back(c); }),
        statuses(system.bus(), bus::channels::kServoStatus, [this](const vine_lcm::servo_status_t& s) {
          const bool calibrating = s.state == vine_lcm::servo_status_t::STATE_CALIBRATING;
          if (calibrating && !alpha_at_first_stroke) alpha_at_first_stroke = alpha;
          if (calibrating) max_alpha_while_calibrating = std::max(max_alpha_while_calibrating, alpha);
          if (s.state == vine_lcm::servo_status_t::STATE_CALIBRATION_FAILED) last_refusal_status = s.calibration_status;
        }),
        growth(system.bus(), bus::channels::kGrowthState,
               [this](const vine_lcm::growth_state_t& g) { alpha = g.alpha; }) {}
  double alpha = 0.0;
  std::optional<double> alpha_at_first_stroke;
  double max_alpha_while_calibrating = 0.0;
  std::string last_refusal_status;
  std::vector<vine_lcm::jacobian_calibration_t> outcomes;
  bus::Subscription<vine_lcm::jacobian_calibration_t> calibrations;
  bus::Subscription<vine_lcm::servo_status_t> statuses;
  bus::Subscription<vine_lcm::growth_state_t> growth;
};

// No start-up phase: the scenario's operator grows the robot from t = 1 s while the servo
// calibrates; the servo's hold keeps the length through every stroke, and its release lets
// the robot grow once the calibration is accepted.
TEST(CalibrationLockstep, TheServoHoldsGrowthWhileItStrokes) {
  sim::Scenario scenario = shipped("fig19_grow_to_light");
  scenario.duration_s = 40.0;
  LockstepOptions options = shippedOptions(scenario);
  options.max_calibration_s = 0.0;
  LockstepSystem system(scenario, options);
  GrowthWatch watch(system);
  const RunSummary summary = system.run();
  ASSERT_TRUE(summary.calibration_ok) << summary.calibration_failure;
  ASSERT_TRUE(watch.alpha_at_first_stroke);
  std::printf("alpha %.4f at the first stroke, at most %.4f while calibrating, %.4f at the end\n",
              *watch.alpha_at_first_stroke, watch.max_alpha_while_calibrating, watch.alpha);
  EXPECT_LT(watch.max_alpha_while_calibrating - *watch.alpha_at_first_stroke, 0.002);  // one 1 ms growth tick
  EXPECT_GT(watch.alpha, watch.max_alpha_while_calibrating + 0.1);  // released: it grew afterwards
}

// A dead sPAM 2 in the true robot: refused with a sentence naming it, everywhere a user
// looks; growth stays held although the scenario's operator would grow the robot; grown on
// purpose by the operator (a growth rate on VINE_GROWTH_CMD), the servo tries again once the
// robot is retry_after_growth_alpha longer, holding growth again while it strokes.
TEST(CalibrationLockstep, ARefusalKeepsGrowthHeldSaysWhyAndRetriesAfterGrowth) {
  sim::Scenario scenario = shipped("fig19_grow_to_light");
  scenario.truth.spams[1].stiffness_per_kpa_n_per_m = 1e-6;
  scenario.duration_s = 60.0;  // each try doubles the dead sPAM's bend bound up to the pressure limit
  const LockstepOptions options = shippedOptions(scenario);
  LockstepSystem system(scenario, options);
  GrowthWatch watch(system);
  std::optional<std::int64_t> refused_us;
  double alpha_after_refusal = 0.0;
  std::int64_t growth_sequence = 0;
  const RunSummary summary = system.run([&](std::int64_t now_us) {
    if (!refused_us && !watch.outcomes.empty()) refused_us = now_us;
    if (refused_us && now_us == *refused_us + 5'000'000) {  // 5 s later (the scenario grows from 1 s): still held
      alpha_after_refusal = watch.alpha;
      vine_lcm::growth_command_t grow{};
      grow.utime = now_us;
      grow.sequence = ++growth_sequence;
      grow.kind = vine_lcm::growth_command_t::KIND_RATE;
      grow.rate_per_s = 0.04;
      bus::publish(system.bus(), bus::channels::kGrowthCommand, grow);
    }
  });
  ASSERT_GE(watch.outcomes.size(), 2u) << "refused, then retried after growth";
  const vine_lcm::jacobian_calibration_t& first = watch.outcomes[0];
  EXPECT_FALSE(first.ok);
  EXPECT_EQ(first.status.rfind("sPAM 2's largest stroke", 0), 0u) << first.status;
  EXPECT_EQ(watch.last_refusal_status, watch.outcomes.back().status);
  EXPECT_FALSE(summary.calibration_ok);
  EXPECT_EQ(summary.calibration_failure, watch.outcomes.back().status);
  EXPECT_EQ(summary.calibration_attempts, static_cast<int>(watch.outcomes.size()));
  EXPECT_NEAR(alpha_after_refusal, scenario.growth.initial_alpha, 1e-6) << "a refusal released growth";
  const double retry_alpha = watch.max_alpha_while_calibrating;  // the retry's length (held)
  EXPECT_GE(retry_alpha, scenario.growth.initial_alpha + options.servo.calibration.retry_after_growth_alpha - 1e-3);
  EXPECT_LT(retry_alpha, scenario.growth.initial_alpha + options.servo.calibration.retry_after_growth_alpha + 0.01);
  std::printf("refused: \"%s\"; retried at alpha %.3f (started at %.3f)\n", first.status.c_str(), retry_alpha,
              scenario.growth.initial_alpha);
}

}  // namespace
}  // namespace vine::nodes
