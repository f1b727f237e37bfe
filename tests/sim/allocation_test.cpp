// No allocation in the physics loop or the renderer once running (counted through the
// global operator new of this test executable).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <new>
#include <string>

#include "sim_test_support.hpp"
#include "vine/sim/scenario_operator.hpp"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
std::string escaped;  // keeps the control allocation observable
}  // namespace

void* operator new(std::size_t size) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace vine::sim {
namespace {

long allocationsDuring(const std::function<void()>& work) {
  allocations = 0;
  counting = true;
  work();
  counting = false;
  return allocations.load();
}

// Ticks (with gravity and growth: Newton, Hessian refreshes, pneumatics, sensors, the
// operator) and frames allocate nothing after the first frame has sized its buffer.
TEST(Allocation, NoneWhileSteppingAndRendering) {
  Scenario s = testing::shippedScenario("fig1_two_targets.yaml");
  Simulator sim(s);
  ScenarioOperator op(s);
  CameraFrame frame;
  sim.renderFrame(frame);
  std::vector<ImuSample> imu;
  imu.reserve(64);
  const long count = allocationsDuring([&] {
    for (int k = 0; k < 60; ++k) {
      op.act(sim);
      sim.setPressureSetpoints({Pressures(0.1 * k, 1.0, 0.5), 13.8});
      sim.step(1.0 / 30.0);
      imu.clear();
      sim.imuSamplesSince(0, imu);
      sim.renderFrame(frame);
    }
  });
  EXPECT_EQ(count, 0);
  EXPECT_GT(sim.groundTruth().alpha, s.growth.initial_alpha);  // it did grow
  // The counter itself works: a real allocation is seen.
  EXPECT_GT(allocationsDuring([] { escaped = std::string(200, 'x'); }), 0);
}

// The same with every camera effect on: the pose history, the sub-exposure renders, the
// row-tiled rolling shutter, auto-exposure and JPEG allocate nothing once running (libjpeg's
// own working memory is malloc'ed inside each encode and decode, not counted here).
TEST(Allocation, NoneWhileRenderingWithCameraEffects) {
  Scenario s = testing::shippedScenario("fig1_two_targets.yaml");
  s.camera_effects.exposure_s = 0.01;
  s.camera_effects.motion_blur_samples = 4;
  s.camera_effects.vignetting = 0.4;
  s.camera_effects.auto_exposure = true;
  s.camera_effects.jpeg_quality = 80;
  s.camera_effects.rolling_shutter_readout_s = 0.02;
  Simulator sim(s);
  CameraFrame frame;
  sim.renderFrame(frame);
  const long count = allocationsDuring([&] {
    for (int k = 0; k < 10; ++k) {
      sim.setPressureSetpoints({Pressures(0.2 * k, 1.0, 0.5), 13.8});
      sim.step(1.0 / 30.0);
      sim.renderFrame(frame);
    }
  });
  EXPECT_EQ(count, 0);
}

}  // namespace
}  // namespace vine::sim
