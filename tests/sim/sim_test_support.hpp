#pragma once
// Helpers for the simulator tests: shipped scenarios, dark test scenes, blob centroids.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vine/demand.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/sim/simulator.hpp"

namespace vine::sim::testing {

inline std::string configPath(const std::string& relative) {
  return std::string(VINE_SOURCE_DIR) + "/config/" + relative;
}

inline Scenario shippedScenario(const std::string& name) {
  return sim::loadScenarioYaml(configPath("scenarios/" + name));
}

/// A scenario with no scene, no noise, gravity off: a black world in which to place lights.
inline Scenario darkScenario() {
  Scenario s = shippedScenario("fig17_step_15deg.yaml");
  s.scene = SceneSpec{};
  s.scene.background_rgb = Rgb{0.0f, 0.0f, 0.0f};
  s.targets.clear();
  s.noise = NoiseOptions{0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  s.effects = Effects{false, false, false, false};
  return s;
}

/// A dim light target (peak below saturation) at p_Base.
inline TargetSpec dimLight(const Eigen::Vector3d& p_Base) {
  TargetSpec t;
  t.kind = TargetKind::kLight;
  t.position_m = p_Base;
  t.light.position_m = p_Base;
  t.light.radius_m = 1e-4;  // a point: the blob is blob_sigma_px wide
  t.light.intensity = 0.8;
  return t;
}

/// Intensity-weighted centroid (green channel) of the pixels within `radius` of `near`.
inline Eigen::Vector2d centroid(const CameraFrame& f, const Eigen::Vector2d& near, double radius) {
  double sum = 0.0, su = 0.0, sv = 0.0;
  for (int v = std::max(0, int(near.y() - radius)); v <= std::min(int(f.height) - 1, int(near.y() + radius)); ++v) {
    for (int u = std::max(0, int(near.x() - radius)); u <= std::min(int(f.width) - 1, int(near.x() + radius)); ++u) {
      const double w = f.bgr[(static_cast<std::size_t>(v) * f.width + u) * 3 + 1];
      sum += w;
      su += w * u;
      sv += w * v;
    }
  }
  return sum > 0.0 ? Eigen::Vector2d(su / sum, sv / sum) : Eigen::Vector2d(-1, -1);
}

inline const std::uint8_t* pixel(const CameraFrame& f, int u, int v) {
  return &f.bgr[(static_cast<std::size_t>(v) * f.width + u) * 3];
}

}  // namespace vine::sim::testing
