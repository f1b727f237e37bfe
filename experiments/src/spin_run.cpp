#include "vine/experiments/spin_run.hpp"

#include <algorithm>
#include <cmath>

#include "vine/angles.hpp"
#include "vine/kinematics.hpp"
#include "vine/servo/spin_estimator.hpp"
#include "vine/sim/simulator.hpp"

namespace vine::experiments {
namespace {

// The bend: one sPAM after another leads as the direction turns (p_i >= 0), ramping in
// over the first period so the run starts straight.
Pressures bendPressures(const RobotParameters& robot, const SpinRunOptions& o, double t_s) {
  const double ramp = std::clamp((t_s - o.reference_s) / o.bend_period_s, 0.0, 1.0);
  const double direction = 2 * kPi * t_s / o.bend_period_s;
  Pressures p;
  for (int i = 0; i < kNumSpams; ++i) {
    p[i] = ramp * o.bend_pressure_kpa * 0.5 * (1.0 + std::cos(direction - robot.spams[i].angle_rad));
  }
  return p;
}

// A triangle wave of beta keyframes (linear in between), zero during the reference.
std::vector<sim::SpinKeyframe> spinScript(const SpinRunOptions& o) {
  std::vector<sim::SpinKeyframe> script{{0.0, 0.0}, {o.reference_s, 0.0}};
  double sign = 1.0;
  for (double t = o.reference_s + 0.25 * o.spin_period_s; t < o.duration_s + o.spin_period_s; t += 0.5 * o.spin_period_s) {
    script.push_back({t, sign * o.spin_amplitude_deg});
    sign = -sign;
  }
  return script;
}

void accumulate(SpinErrorStats& s, double error_deg) {
  s.rms_deg += error_deg * error_deg;
  s.max_deg = std::max(s.max_deg, std::fabs(error_deg));
}

}  // namespace

SpinRun runSpinExperiment(const sim::Scenario& scenario, const SpinRunOptions& o) {
  sim::Scenario s = scenario;
  s.targets.clear();
  s.open_loop = sim::OpenLoopSpec{};
  s.growth.rate_per_s = 0.0;
  s.duration_s = o.duration_s;
  s.spin = sim::SpinModel{};
  s.spin.script = spinScript(o);
  sim::Simulator sim(s);
  const KinematicsModel model(s.robot);  // the controller's (wrong) model
  servo::SpinOptions eq50_options, aided_options;
  eq50_options.estimator = servo::SpinEstimatorKind::kEq50;
  servo::SpinEstimator eq50(eq50_options), aided(aided_options);
  const double alpha = s.growth.initial_alpha;
  std::vector<sim::ImuSample> imu;
  std::uint64_t last_sequence = 0;
  Eigen::Vector3d reference_sum = Eigen::Vector3d::Zero();
  SpinRun run;
  while (sim.nowUs() * 1e-6 < o.duration_s - 1e-9) {
    const double t = sim.nowUs() * 1e-6;
    sim.setPressureSetpoints({bendPressures(s.robot, o, t), s.growth.main_tube_kpa});
    sim.step(0.01);
    imu.clear();
    sim.imuSamplesSince(last_sequence, imu);
    for (const sim::ImuSample& m : imu) {
      last_sequence = m.sequence;
      const double t_m = m.utime * 1e-6;
      const Eigen::Matrix3d R_BaseTip = model.tipPose(alpha, sim.sensorPressures().spam_kpa.cwiseMax(0.0)).R_BaseTip;
      if (t_m < o.reference_s) {  // straight and beta = 0: the calibration-time gravity
        reference_sum += m.gravity_Camera_mps2;
        continue;
      }
      if (!eq50.hasReference()) {
        const servo::GravityReference reference = servo::gravityReferenceAt(model.tipPose(alpha, Pressures::Zero()).R_BaseTip, reference_sum);
        eq50.setReference(reference);
        aided.setReference(reference);
      }
      const servo::SpinEstimate& e50 = eq50.update(m.gravity_Camera_mps2, R_BaseTip);
      const servo::SpinEstimate& ema = aided.update(m.gravity_Camera_mps2, R_BaseTip);
      const sim::GroundTruth& g = sim.groundTruth();
      const double bend_deg = std::acos(std::clamp(g.tip.R_BaseTip(2, 2), -1.0, 1.0)) / kRadPerDeg;
      run.trace.t_s.push_back(t_m);
      run.trace.true_beta_deg.push_back(g.beta_rad / kRadPerDeg);
      run.trace.eq50_deg.push_back(e50.beta_rad / kRadPerDeg);
      run.trace.model_aided_deg.push_back(ema.beta_rad / kRadPerDeg);
      run.trace.bend_deg.push_back(bend_deg);
      const bool observable = e50.observable && ema.observable;
      run.trace.observable.push_back(observable);
      run.max_bend_deg = std::max(run.max_bend_deg, bend_deg);
      if (!observable) continue;
      accumulate(run.eq50, std::remainder(e50.beta_rad - g.beta_rad, 2 * kPi) / kRadPerDeg);
      accumulate(run.model_aided, std::remainder(ema.beta_rad - g.beta_rad, 2 * kPi) / kRadPerDeg);
      ++run.samples;
    }
  }
  if (run.samples > 0) {
    run.eq50.rms_deg = std::sqrt(run.eq50.rms_deg / run.samples);
    run.model_aided.rms_deg = std::sqrt(run.model_aided.rms_deg / run.samples);
  }
  return run;
}

}  // namespace vine::experiments
