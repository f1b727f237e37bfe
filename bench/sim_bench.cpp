// Speed of the simulator. Targets on one core of the shared 2-core machine:
// BM_RenderFrame >= 300 frames/s at 640x480 for the grow-to-light scene (so that a simulated
// minute of 30 Hz video takes seconds), without camera effects; each effect's cost per frame
// beside it (BM_RenderFrameCameraEffect); a physics tick (1 ms of simulated time) well under
// 1 ms, with gravity (warm-started Newton on 16 segments) and without (uniform segments).
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "vine/sim/scenario_yaml.hpp"
#include "vine/sim/scenario_operator.hpp"
#include "vine/sim/simulator.hpp"

namespace vine::sim {
namespace {

Scenario scenarioFile(const std::string& name) {
  return sim::loadScenarioYaml(std::string(VINE_SOURCE_DIR) + "/config/scenarios/" + name);
}

// One 640x480 frame of the grow-to-light scene (Fig. 19), camera at the robot's tip.
void BM_RenderFrame(benchmark::State& state) {
  Simulator sim(scenarioFile("fig19_grow_to_light.yaml"));
  CameraFrame frame;
  sim.renderFrame(frame);  // sizes the buffer
  for (auto _ : state) {
    sim.renderFrame(frame);
    benchmark::DoNotOptimize(frame.bgr.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond);

// The cost of each camera effect (sim/camera_effects.hpp): the same frame as BM_RenderFrame
// with one effect on, or all of them (argument 6); argument 0 is the plain frame, the
// baseline of the ratios, measured in the same run. The robot grows and bends, so that
// motion blur and the rolling shutter see the camera move.
enum class CameraEffectCase { kNone, kMotionBlur, kVignetting, kAutoExposure, kJpeg, kRollingShutter, kAll };

CameraEffects cameraEffectsFor(CameraEffectCase c) {
  CameraEffects e;
  const bool all = c == CameraEffectCase::kAll;
  if (all || c == CameraEffectCase::kMotionBlur) {
    e.exposure_s = 1.0 / 60.0;
    e.motion_blur_samples = 8;
  }
  if (all || c == CameraEffectCase::kVignetting) e.vignetting = 0.4;
  if (all || c == CameraEffectCase::kAutoExposure) e.auto_exposure = true;
  if (all || c == CameraEffectCase::kJpeg) e.jpeg_quality = 75;
  if (all || c == CameraEffectCase::kRollingShutter) e.rolling_shutter_readout_s = 0.025;
  return e;
}

void BM_RenderFrameCameraEffect(benchmark::State& state) {
  static const char* const kNames[] = {"plain", "motion_blur_8", "vignetting", "auto_exposure", "jpeg_q75",
                                       "rolling_shutter", "all"};
  Scenario scenario = scenarioFile("fig19_grow_to_light.yaml");
  scenario.camera_effects = cameraEffectsFor(static_cast<CameraEffectCase>(state.range(0)));
  Simulator sim(scenario);
  sim.setGrowthRate(0.04);
  sim.setPressureSetpoints({Pressures(3.0, 0.0, 1.0), 13.8});
  sim.step(0.5);  // moving: growing and bending
  CameraFrame frame;
  sim.renderFrame(frame);  // sizes the buffer
  for (auto _ : state) {
    sim.renderFrame(frame);
    benchmark::DoNotOptimize(frame.bgr.data());
  }
  state.SetLabel(kNames[state.range(0)]);
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderFrameCameraEffect)->DenseRange(0, 6)->Unit(benchmark::kMillisecond);

// One physics tick (1 ms) while growing under gravity with moving set-points: pneumatics,
// growth, spin, hysteresis, the 16-segment shape (warm-started Newton), sensors.
void BM_SimPhysicsTickGravity(benchmark::State& state) {
  Scenario scenario = scenarioFile("fig19_grow_to_light.yaml");
  scenario.truth.limits.alpha_max = 1e9;  // keep growing however long the benchmark runs
  Simulator sim(scenario);
  sim.setGrowthRate(0.04);
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    sim.setPressureSetpoints({Pressures(3.0 + 2.0 * std::sin(t), 2.0 + 2.0 * std::cos(0.7 * t), 1.0), 13.8});
    sim.step(1e-3);
    benchmark::DoNotOptimize(sim.groundTruth().tip.p_BaseTip_Base);
  }
  state.counters["hessian_updates"] = sim.groundTruth().shape.hessian_updates;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimPhysicsTickGravity)->Unit(benchmark::kMicrosecond);

// The same without gravity (a robot on a table, Figs. 15-16): segments all alike.
void BM_SimPhysicsTickNoGravity(benchmark::State& state) {
  Simulator sim(scenarioFile("fig16_bode_46in.yaml"));
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    sim.setPressureSetpoints({Pressures(5.0 + 4.0 * std::sin(t), 5.0 - 4.0 * std::sin(t), 0.0), 13.8});
    sim.step(1e-3);
    benchmark::DoNotOptimize(sim.groundTruth().tip.p_BaseTip_Base);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimPhysicsTickNoGravity)->Unit(benchmark::kMicrosecond);

// A cold shape solve under gravity (no warm start, Hessian built from scratch).
void BM_SimShapeSolveCold(benchmark::State& state) {
  const Scenario scenario = scenarioFile("fig19_grow_to_light.yaml");
  BackboneLoad load;
  load.gravity_Base_mps2 = scenario.base_pose.R_WorldBase.transpose() * Eigen::Vector3d(0, 0, -kStandardGravityMps2);
  load.backbone_kg_per_m = scenario.physics.mass.backbone_kg_per_m;
  load.tip_kg = scenario.physics.mass.tip_kg;
  int iterations = 0;
  for (auto _ : state) {
    DiscreteBackbone backbone(scenario.truth, scenario.physics, false);
    iterations = backbone.solve(1.0, Pressures(4.0, 1.0, 2.0), load).iterations;
    benchmark::DoNotOptimize(backbone.tipPose());
  }
  state.counters["newton_iterations"] = iterations;
}
BENCHMARK(BM_SimShapeSolveCold)->Unit(benchmark::kMicrosecond);

// A simulated minute of the grow-to-light scenario at 30 Hz video, lockstep: 60 000
// physics ticks and 1800 rendered frames.
void BM_SimMinuteWithVideo(benchmark::State& state) {
  const Scenario scenario = scenarioFile("fig19_grow_to_light.yaml");
  for (auto _ : state) {
    Simulator sim(scenario);
    ScenarioOperator op(scenario);
    CameraFrame frame;
    for (int k = 0; k < 1800; ++k) {
      op.act(sim);
      sim.step(1.0 / 30.0);
      sim.renderFrame(frame);
    }
    benchmark::DoNotOptimize(frame.bgr.data());
  }
}
BENCHMARK(BM_SimMinuteWithVideo)->Unit(benchmark::kSecond)->Iterations(1);

// Contact: Fig. 18's robot grown into its tunnel and pushed against the wall by a
// bend, so that samples touch throughout; argument 0 runs the same with contact off (the
// baseline of the ratio, measured in the same run).
Scenario tunnelContactScenario(bool contact) {
  Scenario scenario = scenarioFile("fig18_tunnel_to_light.yaml");
  scenario.truth.limits.alpha_max = 0.9;
  scenario.growth.initial_alpha = 0.6;  // the tip 5 cm inside the tunnel
  scenario.contact.enabled = contact;
  return scenario;
}

void setTunnelSetpoints(Simulator& sim, double t) {
  sim.setPressureSetpoints({Pressures(3.0 + 2.0 * std::sin(t), 2.0 + 2.0 * std::cos(0.7 * t), 1.0), 13.8});
}

// One physics tick (1 ms) with contact on (1) or off (0): pneumatics, growth, the shape with
// the tunnel's penalty and friction, sensors. Grows from 25 to 38 cm, then holds.
void BM_SimPhysicsTickTunnel(benchmark::State& state) {
  Simulator sim(tunnelContactScenario(state.range(0) != 0));
  sim.setGrowthRate(0.01);
  double t = 0.0, touching = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    setTunnelSetpoints(sim, t);
    sim.step(1e-3);
    touching += static_cast<double>(sim.groundTruth().contacts.size());
    benchmark::DoNotOptimize(sim.groundTruth().tip.p_BaseTip_Base);
  }
  state.counters["samples_touching"] = touching / static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimPhysicsTickTunnel)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Ten simulated seconds of the same with the 640x480 camera at 30 Hz (300 frames): the
// real-time factor (simulated / wall time) must stay above 1 with contact on.
void BM_SimTenSecondsTunnelWithVideo(benchmark::State& state) {
  const Scenario scenario = tunnelContactScenario(state.range(0) != 0);
  double simulated_s = 0.0;
  for (auto _ : state) {
    Simulator sim(scenario);
    sim.setGrowthRate(0.01);
    CameraFrame frame;
    for (int k = 1; k <= 300; ++k) {
      setTunnelSetpoints(sim, k / 30.0);
      sim.step(1.0 / 30.0);
      sim.renderFrame(frame);
    }
    simulated_s += 10.0;
    benchmark::DoNotOptimize(frame.bgr.data());
  }
  state.counters["real_time_factor"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimTenSecondsTunnelWithVideo)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace vine::sim
