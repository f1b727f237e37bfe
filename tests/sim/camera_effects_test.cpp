// The camera effects (sim/camera_effects.hpp), each against its closed form: the motion-blur
// streak against speed x exposure, the rolling shutter's shear against speed x readout, the
// vignetting profile, the auto-exposure's first-order step response, JPEG's error against
// quality; and all of them off is the ideal camera bit for bit.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>

#include "sim_test_support.hpp"
#include "vine/angles.hpp"
#include "vine/sim/renderer.hpp"

namespace vine::sim {
namespace {

using testing::centroid;
using testing::darkScenario;
using testing::dimLight;
using testing::pixel;

Eigen::Matrix3d panned(double angle_rad) { return Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitY()).toRotationMatrix(); }

/// A renderer of `scene` and `targets` with World = Base (the base at the origin, unrotated).
struct TestCamera {
  TestCamera(const Scenario& s, const SceneSpec& scene, const std::vector<TargetSpec>& targets, const CameraEffects& effects)
      : renderer(visp::FisheyeCamera(s.camera), makeRenderScene(scene, targets, BasePose{}), s.noise, 11, effects) {}
  CameraFrame render(const CameraPoseHistory& poses, std::int64_t frame_us) {
    CameraFrame f;
    f.width = renderer.camera().intrinsics().width;
    f.height = renderer.camera().intrinsics().height;
    renderer.render(poses, frame_us, noise, f.bgr);
    return f;
  }
  Renderer renderer;
  RandomStream noise{5};
};

/// The green channel summed over rows [v0 - 6, v0 + 6], one value per column.
std::vector<double> columnProfile(const CameraFrame& f, int v_centre) {
  std::vector<double> profile(f.width, 0.0);
  for (int v = v_centre - 6; v <= v_centre + 6; ++v) {
    for (unsigned u = 0; u < f.width; ++u) profile[u] += pixel(f, static_cast<int>(u), v)[1];
  }
  return profile;
}

/// The extent of a streak: where its profile crosses half its plateau (the median over the
/// middle half of [first, last], the columns above half the peak), interpolated linearly.
double streakLengthPx(const std::vector<double>& profile) {
  const double peak = *std::max_element(profile.begin(), profile.end());
  int first = 0, last = static_cast<int>(profile.size()) - 1;
  while (profile[first] < 0.5 * peak) ++first;
  while (profile[last] < 0.5 * peak) --last;
  std::vector<double> middle(profile.begin() + first + (last - first) / 4, profile.begin() + last - (last - first) / 4 + 1);
  std::nth_element(middle.begin(), middle.begin() + middle.size() / 2, middle.end());
  const double half = 0.5 * middle[middle.size() / 2];
  int left = 0, right = static_cast<int>(profile.size()) - 1;
  while (profile[left] < half) ++left;
  while (profile[right] < half) --right;
  const double left_px = left - 1 + (half - profile[left - 1]) / (profile[left] - profile[left - 1]);
  const double right_px = right + (profile[right] - half) / (profile[right] - profile[right + 1]);
  return right_px - left_px;
}

// A point light 2 m ahead while the camera pans at omega during the exposure: its image
// moves at v = du/dtheta omega (= px omega near the centre), and the averaged sub-exposure
// renders draw a streak of length v T_e, with ends at half its plateau.
TEST(CameraEffects, MotionBlurStreakIsSpeedTimesExposure) {
  const Scenario s = darkScenario();
  TargetSpec light = dimLight(Eigen::Vector3d(0.0, 0.0, 2.0));
  light.light.intensity = 8.0;  // the streak's plateau near 150 DN
  const double exposure_s = 0.02, omega_rad_per_s = 40.0 / (s.camera.px * exposure_s);
  const auto R_BaseCamera = [&](double t_s) { return panned(omega_rad_per_s * (t_s - 0.5 * exposure_s)); };
  CameraPoseHistory poses(4);
  poses.record(0, R_BaseCamera(0.0), Eigen::Vector3d::Zero());
  poses.record(20000, R_BaseCamera(exposure_s), Eigen::Vector3d::Zero());

  const visp::FisheyeCamera camera(s.camera);
  Eigen::Vector2d start, end;
  ASSERT_TRUE(camera.project(R_BaseCamera(0.0).transpose() * light.position_m, start));
  ASSERT_TRUE(camera.project(R_BaseCamera(exposure_s).transpose() * light.position_m, end));
  const double expected_px = (end - start).norm();
  EXPECT_NEAR(expected_px, s.camera.px * omega_rad_per_s * exposure_s, 0.005 * expected_px);  // v T_e, v = px omega

  CameraEffects blur;
  blur.exposure_s = exposure_s;
  blur.motion_blur_samples = 32;
  TestCamera blurred(s, s.scene, {light}, blur);
  const double length_px = streakLengthPx(columnProfile(blurred.render(poses, 20000), 240));
  EXPECT_NEAR(length_px, expected_px, 1.0);
  RecordProperty("streak_px", std::to_string(length_px) + " (expected " + std::to_string(expected_px) + ")");

  // One sample: no streak, the light where the camera points at mid-exposure (straight ahead).
  blur.motion_blur_samples = 1;
  TestCamera sharp(s, s.scene, {light}, blur);
  const CameraFrame frame = sharp.render(poses, 20000);
  EXPECT_LT(streakLengthPx(columnProfile(frame, 240)), 6.0);
  EXPECT_NEAR(centroid(frame, Eigen::Vector2d(s.camera.u0, s.camera.v0), 6.0).x(), s.camera.u0, 0.05);
}

/// A near-vertical edge through the optical axis 1 m ahead: the line n . (x, y) = 0 of the
/// plane z = 1 in Base, n = (cos a, sin a), tilted by a from the vertical so that its
/// crossing of the pixel grid moves from row to row (averaging over rows then measures it
/// to a small fraction of a pixel, as in the slanted-edge method).
struct SlantedEdge {
  double tilt_rad = 5.0 * kRadPerDeg;
  /// Where the edge crosses row v for a camera panned by psi: the column whose ray lies on
  /// it (the lens model, by bisection).
  double column(const visp::FisheyeCamera& camera, double v, double psi_rad) const {
    double lo = camera.intrinsics().u0 - 150.0, hi = camera.intrinsics().u0 + 150.0;
    for (int iteration = 0; iteration < 50; ++iteration) {
      const double u = 0.5 * (lo + hi);
      Eigen::Vector3d ray;
      EXPECT_TRUE(camera.unproject(u, v, ray));
      const Eigen::Vector3d ray_Base = panned(psi_rad) * ray;
      (std::cos(tilt_rad) * ray_Base.x() + std::sin(tilt_rad) * ray_Base.y() < 0.0 ? lo : hi) = u;
    }
    return 0.5 * (lo + hi);
  }
  /// A wall bright on the edge's +n side, dark on the other: one checker edge, cells 10 m.
  PlaneSpec wall() const {
    PlaneSpec p;
    p.normal_world = -Eigen::Vector3d::UnitZ();
    p.axis_world = Eigen::Vector3d(std::cos(tilt_rad), std::sin(tilt_rad), 0.0);
    const Eigen::Vector3d across = p.normal_world.cross(p.axis_world);
    p.point_world_m = Eigen::Vector3d(0.0, 0.0, 1.0) - 5.0 * across;  // the cells' other edge 5 m away
    p.rgb = Rgb{0.8f, 0.8f, 0.8f};          // even cells: n . (x, y) in [0, 10 m)
    p.checker_rgb = Rgb{0.1f, 0.1f, 0.1f};  // odd cells: [-10 m, 0)
    p.checker_m = 10.0;
    return p;
  }
};

/// Rows v - kEdgeRows..v + kEdgeRows, over which an edge is averaged.
constexpr int kEdgeRows = 20;

/// The measured edge (dark to bright, left to right) averaged over the rows around v.
double measuredEdgeColumn(const CameraFrame& f, int v) {
  double sum = 0.0;
  for (int row = v - kEdgeRows; row <= v + kEdgeRows; ++row) {
    const auto green = [&](int u) { return static_cast<double>(pixel(f, u, row)[1]); };
    const double half = 0.5 * (green(200) + green(440));
    int u = 200;
    while (green(u) < half) ++u;
    sum += u - 1 + (half - green(u - 1)) / (green(u) - green(u - 1));
  }
  return sum / (2 * kEdgeRows + 1);
}

// A near-vertical edge 1 m ahead, the camera panning at omega while the rows are read out
// over T_r: row r is exposed at t_f - T_r + (r / H) T_r, so the edge at row r lies where the
// lens puts it for the pan at that time, and two rows are sheared, beyond the edge's own
// slant, by v T_r (rows apart) / H for an edge moving at v px/s.
TEST(CameraEffects, RollingShutterShearsAMovingEdgeBySpeedTimesReadout) {
  Scenario s = darkScenario();
  const SlantedEdge edge;
  s.scene.planes = {edge.wall()};
  s.scene.ambient = 1.0;
  s.scene.sun = 0.0;
  const double readout_s = 0.03, omega_rad_per_s = 4.0;
  const std::int64_t frame_us = 30000;  // the readout runs from 0 to 30 ms
  const auto psi = [&](double t_s) { return omega_rad_per_s * (t_s - 0.5 * readout_s); };
  CameraPoseHistory poses(4);
  poses.record(0, panned(psi(0.0)), Eigen::Vector3d::Zero());
  poses.record(frame_us, panned(psi(readout_s)), Eigen::Vector3d::Zero());
  const visp::FisheyeCamera camera(s.camera);
  // Rows 200.5 px above and below the principal point (v0 = 239.5).
  const int rows = static_cast<int>(s.camera.height), top = 39, bottom = 440;
  const auto rowTimeS = [&](double v) { return readout_s * v / rows; };
  const auto expectedEdge = [&](int v, const std::function<double(int)>& time_s) {  // averaged as measured
    double sum = 0.0;
    for (int row = v - kEdgeRows; row <= v + kEdgeRows; ++row) sum += edge.column(camera, row, psi(time_s(row)));
    return sum / (2 * kEdgeRows + 1);
  };

  CameraEffects rolling;
  rolling.rolling_shutter_readout_s = readout_s;
  TestCamera rolling_camera(s, s.scene, {}, rolling);
  const CameraFrame frame = rolling_camera.render(poses, frame_us);
  TestCamera global_camera(s, s.scene, {}, CameraEffects{});
  const CameraFrame global = global_camera.render(poses, frame_us);  // every row at the readout's end
  for (int v : {top, 240, bottom}) {
    EXPECT_NEAR(measuredEdgeColumn(frame, v), expectedEdge(v, rowTimeS), 0.2) << "row " << v;
    EXPECT_NEAR(measuredEdgeColumn(global, v), expectedEdge(v, [&](int) { return readout_s; }), 0.2) << "row " << v;
  }
  // The edge's speed at mid-readout, at both rows [px/s].
  const auto speed = [&](int v) { return (edge.column(camera, v, 1e-4) - edge.column(camera, v, -1e-4)) / 2e-4 * omega_rad_per_s; };
  const double speed_px_per_s = 0.5 * (speed(top) + speed(bottom));
  EXPECT_NEAR(speed(top), speed(bottom), 0.01 * std::abs(speed_px_per_s));
  const double expected_shear_px = speed_px_per_s * readout_s * (bottom - top) / rows;
  const double shear_px = (measuredEdgeColumn(frame, bottom) - measuredEdgeColumn(frame, top)) -
                          (measuredEdgeColumn(global, bottom) - measuredEdgeColumn(global, top));
  EXPECT_GT(std::abs(expected_shear_px), 10.0);
  EXPECT_NEAR(shear_px, expected_shear_px, 0.5);
  RecordProperty("shear_px", std::to_string(shear_px) + " (expected " + std::to_string(expected_shear_px) + ")");

  // Each row is exactly that row of a global-shutter frame taken at the row's time.
  for (int v : {0, 123, 240, rows - 1}) {
    CameraPoseHistory at_row(2);
    at_row.record(0, poses.at(rowTimeS(v) * 1e6).R_BaseCamera, Eigen::Vector3d::Zero());
    const CameraFrame row_frame = global_camera.render(at_row, 0);
    const std::size_t row_bytes = 3 * static_cast<std::size_t>(s.camera.width);
    EXPECT_TRUE(std::equal(frame.bgr.begin() + v * row_bytes, frame.bgr.begin() + (v + 1) * row_bytes,
                           row_frame.bgr.begin() + v * row_bytes))
        << "row " << v;
  }
}

// A uniform grey field: the brightness at radius r from the principal point is the centre's
// times (1 + a rho^2)^-2, rho = r / r_corner, a = (1 - vignetting)^-1/2 - 1.
TEST(CameraEffects, VignettingFollowsItsCos4Profile) {
  Scenario s = darkScenario();
  s.scene.background_rgb = Rgb{0.8f, 0.8f, 0.8f};
  const double centre_dn = 0.8 * 255.0;
  const double u0 = s.camera.u0, v0 = s.camera.v0;
  const double corner_px = std::hypot(u0, v0);  // the principal point at the image centre
  CameraPoseHistory poses(2);
  poses.record(0, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  for (double vignetting : {0.0, 0.3, 0.6}) {
    CameraEffects effects;
    effects.vignetting = vignetting;
    TestCamera camera(s, s.scene, {}, effects);
    const CameraFrame frame = camera.render(poses, 0);
    const double a = 1.0 / std::sqrt(1.0 - vignetting) - 1.0;
    for (double radius_px : {0.0, 60.0, 120.0, 180.0, 240.0, 300.0}) {
      for (double angle_deg : {0.0, 35.0, 120.0, 200.0}) {
        const int u = static_cast<int>(std::lround(u0 + radius_px * std::cos(angle_deg * kRadPerDeg)));
        const int v = static_cast<int>(std::lround(v0 + radius_px * std::sin(angle_deg * kRadPerDeg)));
        Eigen::Vector3d ray;
        if (u < 0 || v < 0 || u >= int(frame.width) || v >= int(frame.height)) continue;
        if (!camera.renderer.camera().unproject(u, v, ray)) continue;  // outside the image circle
        const double rho = std::hypot(u - u0, v - v0) / corner_px;
        const double expected_dn = centre_dn * std::pow(1.0 + a * rho * rho, -2.0);
        EXPECT_NEAR(pixel(frame, u, v)[1], expected_dn, 0.51) << "vignetting " << vignetting << " at " << u << ", " << v;
      }
    }
  }
  EXPECT_NEAR(std::pow(1.0 + (1.0 / std::sqrt(1.0 - 0.6) - 1.0), -2.0), 0.4, 1e-12);  // V(corner) = 1 - vignetting
}

// The camera inside a grey box, then (a step of the scene's brightness) inside one twice as
// bright: the mean DN jumps, then returns to the target as 1 - exp(-t / tau).
TEST(CameraEffects, AutoExposureFollowsAFirstOrderStepResponse) {
  Scenario s = darkScenario();
  s.scene.ambient = 1.0;
  s.scene.sun = 0.0;
  BoxSpec dim, bright;
  dim.half_size_m = bright.half_size_m = Eigen::Vector3d(1.0, 1.0, 1.0);
  dim.rgb = Rgb{0.25f, 0.25f, 0.25f};
  bright.rgb = Rgb{0.5f, 0.5f, 0.5f};
  bright.center_world_m = Eigen::Vector3d(10.0, 0.0, 0.0);
  s.scene.boxes = {dim, bright};
  CameraEffects effects;
  effects.auto_exposure = true;
  effects.auto_exposure_target_dn = 80.0;
  effects.auto_exposure_time_constant_s = 0.4;
  const std::int64_t frame_period_us = 40000;  // 25 frames/s: tau is 10 frames
  const double tau_frames = effects.auto_exposure_time_constant_s * 1e6 / frame_period_us;

  TestCamera camera(s, s.scene, {}, effects);
  CameraPoseHistory poses(2);
  std::int64_t t_us = 0;
  const auto meanDnInside = [&](const Eigen::Vector3d& p_BaseCamera_Base) {
    poses.record(t_us, Eigen::Matrix3d::Identity(), p_BaseCamera_Base);
    const CameraFrame frame = camera.render(poses, t_us);
    t_us += frame_period_us;
    return static_cast<double>(pixel(frame, 320, 240)[1]);  // a uniform field: every pixel is the mean
  };
  const double first_dn = meanDnInside(dim.center_world_m);
  EXPECT_NEAR(first_dn, 0.25 * 255.0, 0.5);  // gain 1 at the first frame
  double settled_dn = first_dn;
  for (int k = 0; k < 100; ++k) settled_dn = meanDnInside(dim.center_world_m);
  EXPECT_NEAR(settled_dn, effects.auto_exposure_target_dn, 0.5);

  const double jump_dn = meanDnInside(bright.center_world_m);  // the first frame after the step
  EXPECT_NEAR(jump_dn, 2.0 * effects.auto_exposure_target_dn, 1.5);
  for (int k = 1; k <= 40; ++k) {
    const double expected_dn = effects.auto_exposure_target_dn +
                               (jump_dn - effects.auto_exposure_target_dn) * std::exp(-k / tau_frames);
    const double dn = meanDnInside(bright.center_world_m);
    EXPECT_NEAR(dn, expected_dn, 1.5) << k << " frames after the step";
    if (k == static_cast<int>(tau_frames)) {
      EXPECT_NEAR((jump_dn - dn) / (jump_dn - effects.auto_exposure_target_dn), 1.0 - std::exp(-1.0), 0.02);
    }
  }
  EXPECT_GT(camera.renderer.exposureGain(), 0.0);

  // Without auto-exposure the step stays.
  TestCamera fixed(s, s.scene, {}, CameraEffects{});
  poses.record(t_us, Eigen::Matrix3d::Identity(), bright.center_world_m);
  EXPECT_NEAR(pixel(fixed.render(poses, t_us), 320, 240)[1], 0.5 * 255.0, 0.5);
}

/// The root-mean-square difference of two frames [DN].
double rmsDifferenceDn(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += std::pow(double(a[i]) - double(b[i]), 2);
  return std::sqrt(sum / static_cast<double>(a.size()));
}

// JPEG: the decoded frame differs from the sensor's by an error that grows as the quality
// falls and stays bounded; quality 0 is the uncompressed frame.
TEST(CameraEffects, JpegErrorGrowsAsQualityFalls) {
  Scenario s = testing::shippedScenario("fig19_grow_to_light.yaml");  // textures and lights
  s.noise = NoiseOptions{0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // the error of the scene, not of its sensor noise
  const auto frameAt = [&](int quality) {
    s.camera_effects.jpeg_quality = quality;
    Simulator sim(s);
    sim.step(0.1);
    CameraFrame frame;
    sim.renderFrame(frame);
    return frame.bgr;
  };
  const std::vector<std::uint8_t> raw = frameAt(0);
  double previous_rms = 0.0;
  // Bounds: about 1.5 times the errors measured on this scene (1.2, 2.7, 3.8 and 7.0 DN).
  for (const auto& [quality, bound_dn] : std::vector<std::pair<int, double>>{{95, 2.0}, {75, 4.0}, {40, 6.0}, {10, 10.5}}) {
    const double rms = rmsDifferenceDn(frameAt(quality), raw);
    EXPECT_GT(rms, previous_rms) << "quality " << quality;
    EXPECT_LT(rms, bound_dn) << "quality " << quality;
    RecordProperty("rms_dn_q" + std::to_string(quality), std::to_string(rms));
    previous_rms = rms;
  }
}

// Every effect off: the simulator's frames are the ideal renderer's of the same pose and
// noise, bit for bit, on a moving robot (its pose history holds many ticks).
TEST(CameraEffects, AllOffIsTheIdealCameraBitForBit) {
  const Scenario s = testing::shippedScenario("fig19_grow_to_light.yaml");
  Simulator sim(s);
  sim.setGrowthRate(0.05);
  sim.setPressureSetpoints({Pressures(3.0, 0.0, 1.0), 13.8});
  Renderer ideal(visp::FisheyeCamera(s.camera), makeRenderScene(s.scene, s.targets, s.base_pose), s.noise,
                 RandomStream(s.seed, StreamId::kCamera).nextU64());
  RandomStream noise(s.seed, StreamId::kCamera);
  noise.nextU64();  // the draw that seeded the noise table
  CameraFrame frame;
  std::vector<std::uint8_t> expected;
  for (int k = 0; k < 3; ++k) {
    sim.step(0.1);
    sim.renderFrame(frame);
    ideal.render(sim.groundTruth().R_BaseCamera, sim.groundTruth().p_BaseCamera_Base, noise, expected);
    EXPECT_TRUE(frame.bgr == expected) << "frame " << k;
  }
  EXPECT_GT(sim.groundTruth().alpha, s.growth.initial_alpha);
}

// The simulator's pose history: the camera spins at 360 deg/s about its optical axis, and a
// blurred light 30 deg off axis draws an arc of r (360 deg/s) T_e centred on the spin at
// mid-exposure (the image turns by -beta, Eq. 36).
TEST(CameraEffects, SimulatorBlursWithTheCameraMotionDuringTheExposure) {
  Scenario s = darkScenario();
  s.spin.script = {{0.0, 0.0}, {1.0, 360.0}};
  Simulator probe(s);
  const GroundTruth& truth = probe.groundTruth();
  const double off_axis_rad = 30.0 * kRadPerDeg;
  TargetSpec light = dimLight(truth.p_BaseCamera_Base +
                              truth.tip.R_BaseTip * Eigen::Vector3d(std::sin(off_axis_rad), 0.0, std::cos(off_axis_rad)));
  light.light.intensity = 5.0;
  s.targets = {light};
  s.camera_effects.exposure_s = 1.0 / 30.0;
  s.camera_effects.motion_blur_samples = 32;
  Simulator sim(s);
  sim.advanceTo(200000);
  CameraFrame frame;
  sim.renderFrame(frame);
  const Eigen::Vector2d principal(s.camera.u0, s.camera.v0);
  const double radius_px = (sim.targetTruth(0).pixel_uv - principal).norm();
  const double mid_beta_rad = (0.2 - 0.5 * s.camera_effects.exposure_s) * 2.0 * kPi;
  const Eigen::Vector2d mid = principal + radius_px * Eigen::Vector2d(std::cos(-mid_beta_rad), std::sin(-mid_beta_rad));
  const Eigen::Vector2d found = centroid(frame, mid, 16.0) - principal;
  EXPECT_NEAR(std::atan2(found.y(), found.x()), -mid_beta_rad, 0.3 * kRadPerDeg);
  // The arc's length from its second moment along the tangent: L^2 / 12 + sigma^2.
  const Eigen::Vector2d tangent(std::sin(-mid_beta_rad), -std::cos(-mid_beta_rad));
  double sum = 0.0, moment = 0.0;
  for (int v = int(mid.y()) - 16; v <= int(mid.y()) + 16; ++v) {
    for (int u = int(mid.x()) - 16; u <= int(mid.x()) + 16; ++u) {
      const double w = pixel(frame, u, v)[1];
      const double t = (Eigen::Vector2d(u, v) - principal - found).dot(tangent);
      sum += w;
      moment += w * t * t;
    }
  }
  const double blob_sigma_px = s.scene.blob_sigma_px;
  const double arc_px = std::sqrt(12.0 * (moment / sum - blob_sigma_px * blob_sigma_px));
  EXPECT_NEAR(arc_px, radius_px * 2.0 * kPi * s.camera_effects.exposure_s, 1.5);
}

// The history interpolates: exact at records, linear and slerped between, held beyond, and
// it keeps the newest records when full.
TEST(CameraPoseHistory, InterpolatesBetweenRecordsAndHoldsBeyond) {
  CameraPoseHistory h(3);
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d R1 = R0 * Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  h.record(1000, R0, Eigen::Vector3d(0, 0, 0));
  h.record(2000, R1, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(h.at(1000.0).R_BaseCamera == R0);
  EXPECT_TRUE(h.at(2000.0).R_BaseCamera == R1);
  EXPECT_TRUE(h.at(5000.0).p_BaseCamera_Base == Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(h.at(0.0).R_BaseCamera == R0);
  const CameraPose quarter = h.at(1250.0);
  EXPECT_TRUE(quarter.p_BaseCamera_Base.isApprox(Eigen::Vector3d(0.25, 0.5, 0.75), 1e-15));
  EXPECT_TRUE(quarter.R_BaseCamera.isApprox(R0 * Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-12));
  h.record(3000, R0, Eigen::Vector3d(2, 2, 2));
  h.record(4000, R1, Eigen::Vector3d(3, 3, 3));  // the record at 1000 is dropped
  EXPECT_EQ(h.size(), 3u);
  EXPECT_EQ(h.oldestUs(), 2000);
  EXPECT_TRUE(h.at(1000.0).p_BaseCamera_Base == Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(h.at(3500.0).p_BaseCamera_Base.isApprox(Eigen::Vector3d(2.5, 2.5, 2.5), 1e-15));
  h.record(4000, R0, Eigen::Vector3d(4, 4, 4));  // the same time: replaced
  EXPECT_EQ(h.size(), 3u);
  EXPECT_TRUE(h.at(4000.0).p_BaseCamera_Base == Eigen::Vector3d(4, 4, 4));
}

}  // namespace
}  // namespace vine::sim
