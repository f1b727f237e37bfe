// Speed of the servo step. Target on one core of the 2-core CI machine: one control
// step (model-aided spin estimate, Jacobian compensation (Eq. 51), damped error (Eq. 43),
// constrained solve (Eq. 44) and the state machine around them) <= 2 us, no allocation.
// The same constrained problems (recorded from that step) are solved by libvine's BVLS and
// by ViSP's vpQuadProg (box as inequalities), side by side.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "legacy_box_least_squares.hpp"
#include "vine/servo/servo_controller.hpp"
#include "vine/visp/quadprog_box.hpp"

namespace vine::servo {
namespace {

constexpr int kInputs = 1024;  // cycled
constexpr std::int64_t kFrameUs = 33333;

CalibratedJacobian benchCalibration() {
  CalibratedJacobian c;
  for (int i = 0; i < 3; ++i) {
    const double psi = M_PI / 2 + 2 * M_PI * i / 3;
    c.D_p_s.col(i) = 0.35 * Eigen::Vector2d(-std::sin(psi), std::cos(psi));
  }
  c.alpha = 0.8;
  c.gravity_Cam = Eigen::Vector3d(0.0, 9.81, 0.0);
  return c;
}

// A target wandering over the image, the camera spinning, the robot growing: every step is a
// new frame, a new IMU sample and new pressures, so the whole law runs each time.
std::vector<ServoInputs> benchInputs() {
  std::vector<ServoInputs> inputs(kInputs);
  for (int k = 0; k < kInputs; ++k) {
    const double t = k / 30.0;
    ServoInputs& in = inputs[k];
    in.feature.received = true;
    in.feature.target_id = 1;
    in.feature.valid = true;
    in.feature.s = Eigen::Vector2d(0.25 * std::cos(0.7 * t), 0.2 * std::sin(1.3 * t));
    in.feature.uv_px = Eigen::Vector2d(320 + 200 * in.feature.s.x(), 240 + 200 * in.feature.s.y());
    in.imu.received = true;
    in.imu.gravity_Cam = 9.81 * Eigen::Vector3d(std::sin(0.3 * t), std::cos(0.3 * t), 0.05);
    in.pressure.received = true;
    in.pressure.measured_kpa = Pressures(1 + std::sin(t), 1 + std::cos(t), 0.5);
    in.growth.received = true;
    in.growth.alpha = 0.8 + 0.15 * std::sin(0.1 * t);
  }
  return inputs;
}

ServoController benchController(JacobianSource jacobian = JacobianSource::kCalibrated) {
  ServoOptions options;
  options.waypoints.advance_when_aligned = false;
  options.law.jacobian = jacobian;
  ServoController servo(options, RobotParameters::paperDefault(), KannalaBrandtCamera{});
  servo.addWaypoint({1, DesignationKind::kObject, {}});
  servo.useCalibration(benchCalibration());
  return servo;
}

// Steps `servo` once on input k at step number n (fresh sequence numbers and times).
const ServoOutput& stepOnce(ServoController& servo, ServoInputs& in, std::int64_t n) {
  const std::int64_t now = 1000000 + n * kFrameUs;
  in.feature.sequence = n;
  in.feature.frame_utime_us = now - 20000;
  in.imu.sequence = n;
  in.imu.utime_us = now;
  in.pressure.utime_us = now;
  in.growth.utime_us = now;
  return servo.step(now, in);
}

void BM_ServoStep(benchmark::State& state) {
  ServoController servo = benchController();
  std::vector<ServoInputs> inputs = benchInputs();
  std::int64_t n = 0;
  for (auto _ : state) {
    const ServoOutput& out = stepOnce(servo, inputs[n & (kInputs - 1)], n);
    benchmark::DoNotOptimize(out.command.setpoint_kpa);
    ++n;
  }
  state.counters["solver_iterations"] = servo.output().status.solver_iterations;
}
BENCHMARK(BM_ServoStep);

// The same with the model's Jacobian (Eq. 34: kinematics Jacobian and twist maps each step).
void BM_ServoStepModelJacobian(benchmark::State& state) {
  ServoController servo = benchController(JacobianSource::kModel);
  std::vector<ServoInputs> inputs = benchInputs();
  std::int64_t n = 0;
  for (auto _ : state) {
    const ServoOutput& out = stepOnce(servo, inputs[n & (kInputs - 1)], n);
    benchmark::DoNotOptimize(out.command.setpoint_kpa);
    ++n;
  }
}
BENCHMARK(BM_ServoStepModelJacobian);

// One IMU sample into the spin estimate: the estimator in use alone (bend-checked, the
// dearest), against the three side by side that the servo runs (VINE_SPIN_ESTIMATES).
template <typename Estimator>
void spinUpdates(benchmark::State& state, Estimator& estimator) {
  const KinematicsModel model(RobotParameters::paperDefault());
  const std::vector<ServoInputs> inputs = benchInputs();
  std::vector<Eigen::Matrix3d> R_BaseTip;
  for (const ServoInputs& in : inputs) R_BaseTip.push_back(model.tipPose(in.growth.alpha, in.pressure.measured_kpa).R_BaseTip);
  estimator.setReference(gravityReferenceAt(R_BaseTip[0], inputs[0].imu.gravity_Cam));
  std::int64_t n = 0;
  for (auto _ : state) {
    const int k = n++ & (kInputs - 1);
    estimator.update(inputs[k].imu.gravity_Cam, R_BaseTip[k]);
    benchmark::DoNotOptimize(estimator);
  }
}

void BM_SpinUpdateBendCheckedAlone(benchmark::State& state) {
  SpinOptions options;
  options.estimator = SpinEstimatorKind::kBendChecked;
  SpinEstimator estimator(options);
  spinUpdates(state, estimator);
}
BENCHMARK(BM_SpinUpdateBendCheckedAlone);

void BM_SpinUpdateAllThreeSideBySide(benchmark::State& state) {
  SpinEstimators estimators;
  spinUpdates(state, estimators);
}
BENCHMARK(BM_SpinUpdateAllThreeSideBySide);

// The Eq. 44 problems the servo actually solved, recorded from the same run.
const std::vector<BoxLeastSquaresProblem>& recordedProblems() {
  static const std::vector<BoxLeastSquaresProblem> problems = [] {
    ServoController servo = benchController();
    std::vector<ServoInputs> inputs = benchInputs();
    std::vector<BoxLeastSquaresProblem> out;
    const double dt = 1e-6 * kFrameUs;
    const double p_max = RobotParameters::paperDefault().limits.max_pressure_kpa;
    for (std::int64_t n = 0; n < kInputs + 1; ++n) {
      const Pressures before = servo.output().command.setpoint_kpa;
      const ServoStatus& status = stepOnce(servo, inputs[n & (kInputs - 1)], n).status;
      if (n == 0) continue;  // the first step's dt is the nominal period too, but skip it
      BoxLeastSquaresProblem p;
      p.A = status.image_jacobian;
      p.b = status.error_rate;
      const RateBounds bounds = stepRateBounds(before, p_max, dt, HUGE_VAL);
      p.lower = bounds.lower_kpa_per_s;
      p.upper = bounds.upper_kpa_per_s;
      p.preferred = -before / dt;
      out.push_back(p);
    }
    return out;
  }();
  return problems;
}

void BM_ServoBoxLeastSquares_Vine(benchmark::State& state) {
  const std::vector<BoxLeastSquaresProblem>& problems = recordedProblems();
  ActiveSet warm{};
  std::size_t k = 0;
  for (auto _ : state) {
    const BoxLeastSquaresResult r = solveBoxLeastSquares(problems[k], &warm);
    warm = r.active;
    benchmark::DoNotOptimize(r.x);
    k = (k + 1) % problems.size();
  }
}
BENCHMARK(BM_ServoBoxLeastSquares_Vine);

// The same problems with the solve as it was before its floating-point refinement
// (legacy_box_least_squares.cpp): the baseline of the refined solve's cost, in the same run.
void BM_ServoBoxLeastSquares_Legacy(benchmark::State& state) {
  const std::vector<BoxLeastSquaresProblem>& problems = recordedProblems();
  ActiveSet warm{};
  std::size_t k = 0;
  for (auto _ : state) {
    const BoxLeastSquaresResult r = legacy::solveBoxLeastSquares(problems[k], &warm);
    warm = r.active;
    benchmark::DoNotOptimize(r.x);
    k = (k + 1) % problems.size();
  }
}
BENCHMARK(BM_ServoBoxLeastSquares_Legacy);

void BM_ServoBoxLeastSquares_VpQuadProg(benchmark::State& state) {
  const std::vector<BoxLeastSquaresProblem>& problems = recordedProblems();
  visp::QuadProgBoxSolver solver;
  Eigen::Vector3d x;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(problems[k], x));
    benchmark::DoNotOptimize(x);
    k = (k + 1) % problems.size();
  }
}
BENCHMARK(BM_ServoBoxLeastSquares_VpQuadProg);

// vpQuadProg warm-started from the previous problem's active set (its intended sequential use;
// see quadprog_box.hpp for why the cold solve is the reference).
void BM_ServoBoxLeastSquares_VpQuadProgWarm(benchmark::State& state) {
  const std::vector<BoxLeastSquaresProblem>& problems = recordedProblems();
  visp::QuadProgBoxSolver solver;
  Eigen::Vector3d x;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(problems[k], x, /*warm_start=*/true));
    benchmark::DoNotOptimize(x);
    k = (k + 1) % problems.size();
  }
}
BENCHMARK(BM_ServoBoxLeastSquares_VpQuadProgWarm);

}  // namespace
}  // namespace vine::servo
