// The tip camera: fisheye projection as ViSP's, depth-correct rendering, noise, exposure.
#include <gtest/gtest.h>

#include <visp3/core/vpMeterPixelConversion.h>

#include <Eigen/Geometry>
#include <cmath>

#include "sim_test_support.hpp"
#include "support/test_helpers.hpp"
#include "vine/angles.hpp"
#include "vine/sim/renderer.hpp"

namespace vine::sim {
namespace {

using testing::centroid;
using testing::darkScenario;
using testing::dimLight;
using testing::pixel;

/// The camera pose of a straight, fully grown robot (no gravity) and the point `distance`
/// along the ray at (off_axis, azimuth) in the camera frame, in Base.
struct StraightCamera {
  Eigen::Matrix3d R_BaseCamera;
  Eigen::Vector3d p_BaseCamera_Base;
};

StraightCamera straightCamera(const Simulator& sim) {
  return {sim.groundTruth().R_BaseCamera, sim.groundTruth().p_BaseCamera_Base};
}

Eigen::Vector3d direction_Camera(double off_axis_deg, double azimuth_deg) {
  const double t = off_axis_deg * kRadPerDeg, a = azimuth_deg * kRadPerDeg;
  return Eigen::Vector3d(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t));
}

// Known 3-D points across the whole fisheye field land where vpMeterPixelConversion (the same
// vpCameraParameters) puts them: rendered blob centroids against ViSP's projection.
TEST(Render, PointsLandWhereVispProjectsThemAcrossTheField) {
  const Scenario base = darkScenario();
  Simulator probe(base);
  const StraightCamera cam = straightCamera(probe);
  double worst_px = 0.0;
  int checked = 0;
  for (double off_axis : {0.0, 10.0, 30.0, 50.0, 65.0, 75.0, 80.0}) {
    for (double azimuth = 0.0; azimuth < 360.0; azimuth += off_axis == 0.0 ? 360.0 : 37.0) {
      const Eigen::Vector3d d_C = direction_Camera(off_axis, azimuth);
      Eigen::Vector2d expected = Eigen::Vector2d::Zero();
      vpMeterPixelConversion::convertPoint(probe.camera().visp(), d_C.x() / d_C.z(), d_C.y() / d_C.z(),
                                           expected.x(), expected.y());
      if (expected.x() < 6 || expected.y() < 6 || expected.x() > 633 || expected.y() > 473) continue;  // cut by the frame
      Scenario s = base;
      s.targets = {dimLight(cam.p_BaseCamera_Base + cam.R_BaseCamera * (2.0 * d_C))};
      Simulator sim(s);
      CameraFrame frame;
      sim.renderFrame(frame);
      const Eigen::Vector2d found = centroid(frame, expected, 7.0);
      worst_px = std::max(worst_px, (found - expected).norm());
      EXPECT_LT((found - expected).norm(), 0.1) << "off axis " << off_axis << " deg, azimuth " << azimuth;
      // The simulator's own ground truth projects through ViSP too.
      EXPECT_LT((sim.targetTruth(0).pixel_uv - expected).norm(), 1e-9);
      ++checked;
    }
  }
  EXPECT_GE(checked, 30);
  RecordProperty("worst_centroid_error_px", std::to_string(worst_px));
}

// Every ray the renderer casts returns, through ViSP's projection, to its pixel; rays exist
// exactly within half the field of view (the black corners of a 170 degree fisheye).
TEST(Render, PixelRaysAreVispUnprojectionsWithinTheFieldOfView) {
  const Scenario s = darkScenario();
  const visp::FisheyeCamera camera(s.camera);
  int inside = 0;
  for (int v = 0; v < static_cast<int>(s.camera.height); v += 7) {
    for (int u = 0; u < static_cast<int>(s.camera.width); u += 7) {
      Eigen::Vector3d ray;
      const bool valid = camera.unproject(u, v, ray);
      // theta of the pixel from the Kannala-Brandt radius, by bisection on r_d(theta).
      const double r_d = std::hypot((u - s.camera.u0) / s.camera.px, (v - s.camera.v0) / s.camera.py);
      double lo = 0.0, hi = 3.0;
      const std::array<double, 5>& kb = s.camera.kb_coefficients;
      for (int iteration = 0; iteration < 60; ++iteration) {
        const double t = 0.5 * (lo + hi), t2 = t * t;
        const double rt = t * (1 + t2 * (kb[0] + t2 * (kb[1] + t2 * (kb[2] + t2 * kb[3]))));
        (rt < r_d ? lo : hi) = t;
      }
      const bool in_fov = lo < camera.halfFovRad() - 1e-6;
      if (std::abs(lo - camera.halfFovRad()) < 1e-4) continue;  // on the rim
      EXPECT_EQ(valid, in_fov) << "pixel " << u << ", " << v;
      if (!valid) continue;
      ++inside;
      Eigen::Vector2d back;
      ASSERT_TRUE(camera.project(ray, back));
      EXPECT_LT((back - Eigen::Vector2d(u, v)).norm(), 1e-6);
      EXPECT_NEAR(std::acos(ray.z()), lo, 1e-6);
    }
  }
  EXPECT_GT(inside, 4000);
}

// A light on the optical axis lands at the principal point, whatever the camera spin beta.
TEST(Render, LightOnTheAxisLandsAtThePrincipalPointForAnyBeta) {
  for (double beta_deg : {0.0, 17.0, 90.0, -135.0, 200.0}) {
    Scenario s = darkScenario();
    s.spin.initial_deg = beta_deg;
    s.initial_spam_pressures_kpa = Pressures(2.0, 0.0, 1.0);  // bent: the axis is not base z
    Simulator probe(s);
    const GroundTruth& truth = probe.groundTruth();
    s.targets = {dimLight(truth.p_BaseCamera_Base + 1.5 * truth.R_BaseCamera.col(2))};
    Simulator sim(s);
    CameraFrame frame;
    sim.renderFrame(frame);
    const Eigen::Vector2d principal(s.camera.u0, s.camera.v0);
    EXPECT_LT((centroid(frame, principal, 7.0) - principal).norm(), 0.02) << "beta " << beta_deg;
    EXPECT_NEAR(sim.targetTruth(0).off_axis_deg, 0.0, 1e-6);
  }
}

// A target in one of its hidden intervals is not rendered (and reported hidden); before and
// after, it is (a lost-then-reacquired target).
TEST(Render, TargetsVanishDuringTheirHiddenIntervals) {
  Scenario s = darkScenario();
  Simulator probe(s);
  const GroundTruth& truth = probe.groundTruth();
  TargetSpec light = dimLight(truth.p_BaseCamera_Base + 1.5 * truth.R_BaseCamera.col(2));
  light.hidden_intervals = {{0.010, 0.020}};
  s.targets = {light};
  Simulator sim(s);
  const Eigen::Vector2d principal(s.camera.u0, s.camera.v0);
  CameraFrame frame;
  for (const auto& [t_us, hidden] : std::vector<std::pair<std::int64_t, bool>>{{5000, false}, {10000, true}, {19000, true}, {20000, false}}) {
    sim.advanceTo(t_us);
    sim.renderFrame(frame);
    EXPECT_EQ(sim.targetTruth(0).hidden, hidden) << t_us;
    EXPECT_EQ(pixel(frame, 320, 240)[1] < 60, hidden) << t_us << ": centre " << int(pixel(frame, 320, 240)[1]);
  }
}

// Spin turns the image by -beta: a point fixed in the tip frame at image angle a appears at
// a - beta (R_TipCamera = Rz(beta), Eq. 36).
TEST(Render, SpinTurnsTheImageAboutThePrincipalPoint) {
  Scenario s = darkScenario();
  Simulator probe(s);
  const GroundTruth& truth0 = probe.groundTruth();
  const Eigen::Vector3d p_Base = truth0.p_BaseCamera_Base + truth0.tip.R_BaseTip * (1.0 * direction_Camera(40.0, 0.0));
  for (double beta_deg : {0.0, 30.0, -60.0}) {
    s.spin.initial_deg = beta_deg;
    s.targets = {dimLight(p_Base)};
    Simulator sim(s);
    const Eigen::Vector2d uv = sim.targetTruth(0).pixel_uv - Eigen::Vector2d(s.camera.u0, s.camera.v0);
    EXPECT_NEAR(std::atan2(uv.y(), uv.x()) / kRadPerDeg, -beta_deg, 1e-6);
    CameraFrame frame;
    sim.renderFrame(frame);
    EXPECT_LT((centroid(frame, sim.targetTruth(0).pixel_uv, 7.0) - sim.targetTruth(0).pixel_uv).norm(), 0.1);
  }
}

// Depth: the nearest surface wins per pixel; a box between the camera and a light hides it.
TEST(Render, NearerSurfacesHideFartherOnesAndLights) {
  Scenario s = darkScenario();
  Simulator probe(s);
  const StraightCamera cam = straightCamera(probe);
  const Eigen::Matrix3d R_WorldBase = s.base_pose.R_WorldBase;
  const auto world = [&](const Eigen::Vector3d& p_Camera) {
    return Eigen::Vector3d(s.base_pose.p_WorldBase_World + R_WorldBase * (cam.p_BaseCamera_Base + cam.R_BaseCamera * p_Camera));
  };
  const Eigen::Vector3d forward_World = R_WorldBase * cam.R_BaseCamera.col(2);
  PlaneSpec wall;  // a red wall 2 m ahead, facing the camera
  wall.point_world_m = world(Eigen::Vector3d(0, 0, 2.0));
  wall.normal_world = -forward_World;
  wall.axis_world = R_WorldBase * cam.R_BaseCamera.col(0);
  wall.rgb = Rgb{1.0f, 0.0f, 0.0f};
  s.scene.planes = {wall};
  s.scene.ambient = 1.0;
  s.scene.sun = 0.0;
  MarkerSpec ball;  // a green ball 1 m ahead, in front of the wall
  ball.position_m = world(Eigen::Vector3d(0, 0, 1.0));
  ball.radius_m = 0.1;
  ball.rgb = Rgb{0.0f, 1.0f, 0.0f};
  s.scene.markers = {ball};
  BoxSpec box;  // a blue box at 1 m, 30 deg to the right, hiding a light 3 m away behind it
  box.center_world_m = world(1.0 * direction_Camera(30.0, 0.0));
  box.half_size_m = Eigen::Vector3d(0.1, 0.1, 0.1);
  box.rgb = Rgb{0.0f, 0.0f, 1.0f};
  s.scene.boxes = {box};
  s.scene.lights = {LightSpec{"hidden", world(1.5 * direction_Camera(30.0, 0.0)), 0.01, 50.0, Rgb{1, 1, 1}}};
  s.targets = {dimLight(cam.p_BaseCamera_Base + cam.R_BaseCamera * (1.5 * direction_Camera(30.0, 0.0)))};
  Simulator sim(s);
  CameraFrame frame;
  sim.renderFrame(frame);
  const std::uint8_t* centre = pixel(frame, 320, 240);  // the ball (BGR)
  EXPECT_GT(centre[1], 200);
  EXPECT_LT(centre[2], 10);
  Eigen::Vector2d side;  // the box, where the light would be
  ASSERT_TRUE(sim.camera().project(direction_Camera(30.0, 0.0), side));
  const std::uint8_t* box_px = pixel(frame, int(std::lround(side.x())), int(std::lround(side.y())));
  EXPECT_GT(box_px[0], 200);  // blue, no white light on it
  EXPECT_LT(box_px[1], 10);
  EXPECT_LT(box_px[2], 10);
  const std::uint8_t* wall_px = pixel(frame, 320, 120);  // above the ball: the wall
  EXPECT_GT(wall_px[2], 200);
  EXPECT_LT(wall_px[1], 10);
  EXPECT_TRUE(sim.targetTruth(0).occluded);
  // The same ray cast from the camera: the box face is nearer than the light.
  const double hit = sim.renderer().castRay(cam.p_BaseCamera_Base, cam.R_BaseCamera * direction_Camera(30.0, 0.0));
  EXPECT_GT(hit, 0.8);
  EXPECT_LT(hit, 1.0);
  // Without the box the light shows.
  s.scene.boxes.clear();
  Simulator open(s);
  open.renderFrame(frame);
  EXPECT_FALSE(open.targetTruth(0).occluded);
  const std::uint8_t* light_px = pixel(frame, int(std::lround(side.x())), int(std::lround(side.y())));
  EXPECT_EQ(light_px[0], 255);
  EXPECT_EQ(light_px[1], 255);
}

// Tunnels: from inside, the inner wall surrounds the view; the exit shows what lies beyond.
TEST(Render, TunnelSeenFromInsideFramesItsExit) {
  Scenario s = darkScenario();
  Simulator probe(s);
  const StraightCamera cam = straightCamera(probe);
  const Eigen::Matrix3d& R = s.base_pose.R_WorldBase;
  const Eigen::Vector3d eye_World = s.base_pose.p_WorldBase_World + R * cam.p_BaseCamera_Base;
  const Eigen::Vector3d forward_World = R * cam.R_BaseCamera.col(2);
  TunnelSpec tunnel;
  tunnel.start_world_m = eye_World - 0.1 * forward_World;
  tunnel.end_world_m = eye_World + 1.0 * forward_World;
  tunnel.radius_m = 0.1;
  tunnel.rgb = tunnel.inner_rgb = Rgb{0.0f, 0.0f, 1.0f};
  s.scene.tunnels = {tunnel};
  s.scene.ambient = 1.0;
  s.scene.sun = 0.0;
  Simulator sim(s);
  CameraFrame frame;
  sim.renderFrame(frame);
  // The exit subtends atan(0.1 / 1.0) = 5.7 deg: dark there, the wall beyond ~7 deg.
  Eigen::Vector2d exit_px, wall_px;
  ASSERT_TRUE(sim.camera().project(direction_Camera(3.0, 0.0), exit_px));
  ASSERT_TRUE(sim.camera().project(direction_Camera(30.0, 90.0), wall_px));
  EXPECT_LT(pixel(frame, int(exit_px.x()), int(exit_px.y()))[0], 5);
  EXPECT_GT(pixel(frame, int(wall_px.x()), int(wall_px.y()))[0], 100);
}

// Read and shot noise: a flat grey field has the configured spread; exposure scales it.
TEST(Render, NoiseAndExposureFollowTheirSettings) {
  Scenario s = darkScenario();
  s.scene.background_rgb = Rgb{0.4f, 0.4f, 0.4f};
  s.noise.camera_read_dn = 2.0;
  s.noise.camera_shot_dn = 0.25;
  Simulator sim(s);
  CameraFrame frame;
  sim.renderFrame(frame);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int v = 200; v < 280; ++v) {
    for (int u = 280; u < 360; ++u) {
      const double g = pixel(frame, u, v)[1];
      sum += g;
      sum2 += g * g;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.4 * 255, 0.5);
  const double expected_sd = std::sqrt(2.0 * 2.0 + 0.25 * 0.4 * 255 + 1.0 / 12.0);  // + rounding
  EXPECT_NEAR(sd, expected_sd, 0.1 * expected_sd);
  s.camera.exposure = 2.0;
  Simulator bright(s);
  bright.renderFrame(frame);
  EXPECT_NEAR(pixel(frame, 320, 240)[1], 0.8 * 255, 25);
  // Outside the image circle (a corner) there is only read noise on black.
  EXPECT_LT(pixel(frame, 2, 2)[1], 12);
}

}  // namespace
}  // namespace vine::sim
