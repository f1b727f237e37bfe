// Speed of calibration (Sec. V-A). Target on one core of the 2-core CI machine: a 50-sample
// fit with registration (Ceres, Jets through the reduced equilibrium, covariance and rank
// check included) in at most 50 ms (BM_Calibrate50). With the three primary-direction trials
// of the paper's protocol the fit runs a second start from the trial angles
// (BM_Calibrate50WithPrimaryTrials).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>

#include "vine/calibration.hpp"

namespace vine {
namespace {

// The non-symmetric robot of data/calibration/true_robot.yaml.
RobotParameters benchmarkTruth() {
  RobotParameters r = RobotParameters::paperDefault();
  r.backbone.equilibrium_length_m = 0.43;
  r.backbone.axial_stiffness_n_per_m = 620.0;
  r.backbone.bending_stiffness_nm_per_rad = 0.052;
  const double angles_deg[3] = {96.0, 203.0, 341.0}, lengths_m[3] = {0.36, 0.352, 0.365};
  const double stiffness[3] = {12.0, 17.5, 14.0};
  for (int i = 0; i < 3; ++i) {
    r.spams[i].angle_rad = angles_deg[i] * M_PI / 180.0;
    r.spams[i].equilibrium_length_m = lengths_m[i];
    r.spams[i].stiffness_per_kpa_n_per_m = stiffness[i];
  }
  return r;
}

std::vector<TipSample> benchmarkSamples(int random_samples, double primary_pressure_kpa) {
  RigidTransform t;
  t.R_TrackerBase = Eigen::AngleAxisd(2.0, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  t.p_TrackerBase_Tracker = Eigen::Vector3d(0.4, -0.3, 0.6);
  SyntheticDataOptions o;
  o.random_samples = random_samples;
  o.primary_pressure_kpa = primary_pressure_kpa;
  o.noise_m = 0.002;
  o.seed = 7;
  return synthesizeTipSamples(benchmarkTruth(), t, o).samples;
}

void runCalibration(benchmark::State& state, const std::vector<TipSample>& samples) {
  const RobotParameters initial = RobotParameters::paperDefault();
  CalibrationResult r;
  for (auto _ : state) {
    r = calibrate(initial, samples, CalibrationOptions());
    benchmark::ClobberMemory();
  }
  state.counters["mean_error_mm"] = 1e3 * r.mean_error_m;
  state.counters["iterations"] = r.iterations;
}

void BM_Calibrate50(benchmark::State& state) { runCalibration(state, benchmarkSamples(50, 0.0)); }
BENCHMARK(BM_Calibrate50)->Unit(benchmark::kMillisecond);

void BM_Calibrate50WithPrimaryTrials(benchmark::State& state) {
  runCalibration(state, benchmarkSamples(50, 6.9));
}
BENCHMARK(BM_Calibrate50WithPrimaryTrials)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vine
