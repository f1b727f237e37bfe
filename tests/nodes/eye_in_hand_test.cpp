// The eye-in-hand servo with its own tracker on a video file rendered by the simulator at
// test time (the fig. 19 light, off the optical axis): features at frame rate, and commands
// within the limits that bend the tip toward the light; the same through the real vine-servo
// and vine-tracker processes (memq://, commands to a CSV); manual mode and the keys; bad
// sources exit 2.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "support/run_command.hpp"
#include "vine/demand.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/io/csv.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/nodes/eye_in_hand.hpp"
#include "vine/sim/simulator.hpp"
#include "vine/visp/camera.hpp"

namespace vine::nodes {
namespace {

using visp::DisplayOverlay;
using visp::OperatorKey;
using visp::parseOperatorKey;
using visp::parseSourceSpec;

constexpr double kRadToDeg = 57.29577951308232;
constexpr int kFrames = 30;
constexpr double kFps = 30.0;

std::string source(const std::string& relative) { return std::string(VINE_SOURCE_DIR) + "/" + relative; }

sim::Scenario scenario() { return sim::loadScenarioYaml(source("config/scenarios/fig19_grow_to_light.yaml")); }

struct RenderedVideo {
  std::string path;
  Eigen::Vector2d light_uv_px;        // the simulator's truth in the last frame
  Eigen::Vector3d p_BaseLight_Base;
  double alpha = 1.0;
};

/// kFrames of the tip camera (robot held straight, growth not started) as an MJPG video.
const RenderedVideo& video() {
  static const RenderedVideo v = [] {
    RenderedVideo out;
    const sim::Scenario s = scenario();
    sim::Simulator simulator(s);
    out.path = vine::testing::makeTemporaryDirectory("vine_eye_in_hand") + "/light.avi";
    cv::VideoWriter writer(out.path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kFps,
                           cv::Size(static_cast<int>(s.camera.width), static_cast<int>(s.camera.height)), true);
    VINE_DEMAND(writer.isOpened());
    sim::CameraFrame frame;
    for (int k = 0; k < kFrames; ++k) {
      simulator.step(1.0 / kFps);
      simulator.renderFrame(frame);
      writer.write(cv::Mat(static_cast<int>(frame.height), static_cast<int>(frame.width), CV_8UC3, frame.bgr.data()));
    }
    out.light_uv_px = simulator.targetTruth(0).pixel_uv;
    out.p_BaseLight_Base = s.targets[0].position_m;
    out.alpha = simulator.groundTruth().alpha;
    return out;
  }();
  return v;
}

/// The angle between the model tip's optical axis and the light, at pressures p.
double bearingToLightDeg(const KinematicsModel& model, double alpha, const Pressures& p) {
  const TipPose pose = model.tipPose(alpha, p);
  const Eigen::Vector3d to_light = (video().p_BaseLight_Base - pose.p_BaseTip_Base).normalized();
  return std::acos(std::clamp(pose.R_BaseTip.col(2).dot(to_light), -1.0, 1.0)) * kRadToDeg;
}

servo::ServoOptions modelJacobianServo(const RobotParameters& robot) {
  servo::ServoOptions o = io::loadServoYaml(source("config/servo.yaml"), robot);
  o.law.jacobian = servo::JacobianSource::kModel;  // a video cannot answer calibration strokes
  return o;
}

struct EyeInHandRig {
  sim::Scenario s = scenario();
  KannalaBrandtCamera camera = s.camera;
  bus::InMemoryBus bus;
  std::unique_ptr<TrackerNode> tracker;
  std::unique_ptr<ServoNode> servo;
  std::vector<vine_lcm::image_feature_t> features;
  bus::Subscription<vine_lcm::image_feature_t> feature_out{
      bus, bus::channels::kFeature, [this](const vine_lcm::image_feature_t& f) { features.push_back(f); }};

  EyeInHandRig() {
    TrackerNodeOptions t;  // dot: the light
    tracker = std::make_unique<TrackerNode>(t, visp::toVispCamera(camera), bus,
                                            openFrameSource(parseSourceSpec("video:" + video().path), bus));
    ServoNodeOptions o;
    o.servo = modelJacobianServo(s.robot);
    o.subscribe_features = false;
    servo = std::make_unique<ServoNode>(o, s.robot, camera, bus);
    servo::Waypoint w;
    w.target_id = 0;
    w.kind = servo::DesignationKind::kObject;
    servo->controller().addWaypoint(w);
  }
};

TEST(EyeInHand, ServoOnAVideoFileBendsTowardTheLightWithinLimits) {
  EyeInHandRig rig;
  const double max_kpa = rig.s.robot.limits.max_pressure_kpa;
  std::int64_t now = 1'000'000;
  int steps = 0;
  for (; !rig.tracker->source().finished() && steps < 1000; ++steps, now += 10'000) {
    stepWithOwnTracker(*rig.tracker, *rig.servo, now);
    rig.bus.dispatch(0);
    const Pressures& p = rig.servo->output().command.setpoint_kpa;
    ASSERT_TRUE((p.array() >= 0.0).all() && (p.array() <= max_kpa).all()) << p.transpose();
  }
  // One feature per frame, at the light, stamped with the file's frame times.
  ASSERT_EQ(rig.features.size(), static_cast<std::size_t>(kFrames));
  for (std::size_t k = 0; k < rig.features.size(); ++k) {
    EXPECT_TRUE(rig.features[k].valid) << k;
    EXPECT_EQ(rig.features[k].frame_utime, 1'000'000 + std::llround(k * 1e6 / kFps));
  }
  const vine_lcm::image_feature_t& last = rig.features.back();
  // The post the light stands on hides the lower part of its glow: the blob's centre sits
  // about 6 px above the light's projection.
  EXPECT_LT((Eigen::Vector2d(last.pixel_uv[0], last.pixel_uv[1]) - video().light_uv_px).norm(), 8.0);
  EXPECT_EQ(rig.servo->controller().state(), servo::ServoState::kServoing);
  // The commands answer the frames, and bend the tip toward the light.
  const servo::PressureCommand& c = rig.servo->output().command;
  EXPECT_EQ(c.frame_utime_us, last.frame_utime);
  EXPECT_GT(c.setpoint_kpa.maxCoeff(), 0.1);
  const KinematicsModel& model = rig.servo->controller().model();
  const double before_deg = bearingToLightDeg(model, video().alpha, Pressures::Zero());
  const double after_deg = bearingToLightDeg(model, video().alpha, c.setpoint_kpa);
  EXPECT_GT(before_deg, 10.0);
  EXPECT_LT(after_deg, before_deg - 1.0) << "set-point " << c.setpoint_kpa.transpose();
  RecordProperty("bearing_before_deg", std::to_string(before_deg));
  RecordProperty("bearing_after_deg", std::to_string(after_deg));
}

TEST(EyeInHand, ManualModeSteersTheHeadingAndTheKeysDriveIt) {
  EyeInHandRig rig;
  ServoNode& servo = *rig.servo;
  std::int64_t now = 1'000'000;
  for (int k = 0; k < 5; ++k, now += 33'333) stepWithOwnTracker(*rig.tracker, servo, now);
  ASSERT_EQ(servo.controller().state(), servo::ServoState::kServoing);
  // m: manual. With no heading rate the set-point holds.
  ASSERT_TRUE(applyOperatorKey(OperatorKey::kManual, servo, now));
  servo.step(now);
  EXPECT_EQ(servo.controller().state(), servo::ServoState::kManual);
  const Pressures held = servo.output().command.setpoint_kpa;
  servo.step(now += 33'333);
  EXPECT_LT((servo.output().command.setpoint_kpa - held).norm(), 1e-9);
  // d: the desired feature moves right; the law's solve makes J_s q_dot point that way.
  for (int k = 0; k < 10; ++k) {
    applyOperatorKey(OperatorKey::kRight, servo, now);
    servo.step(now += 33'333);
    EXPECT_EQ(servo.output().status.state, servo::ServoState::kManual);
  }
  const Pressures moved = servo.output().command.setpoint_kpa;
  const servo::ImageJacobian& J = servo.output().status.image_jacobian;
  const Eigen::Vector2d predicted = J * (moved - held);
  EXPECT_GT(predicted.x(), 0.0) << predicted.transpose();
  EXPECT_GT(predicted.x(), 3.0 * std::abs(predicted.y())) << predicted.transpose();
  EXPECT_TRUE((moved.array() >= 0.0).all() && (moved.array() <= rig.s.robot.limits.max_pressure_kpa).all());
  // The rate times out: hold.
  servo.step(now += 600'000);
  const Pressures after_timeout = servo.output().command.setpoint_kpa;
  servo.step(now += 33'333);
  EXPECT_LT((servo.output().command.setpoint_kpa - after_timeout).norm(), 1e-9);
  // VINE_MANUAL with enable false: back to the servo. Space pauses (holding), space resumes.
  vine_lcm::manual_command_t m{};
  m.utime = now;
  m.enable = false;
  bus::publish(rig.bus, bus::channels::kManual, m);
  rig.bus.dispatch(0);
  servo.step(now += 33'333);
  EXPECT_EQ(servo.controller().state(), servo::ServoState::kServoing);
  applyOperatorKey(OperatorKey::kPause, servo, now);
  servo.step(now += 33'333);
  EXPECT_EQ(servo.controller().state(), servo::ServoState::kHolding);
  applyOperatorKey(OperatorKey::kPause, servo, now);
  servo.step(now += 33'333);
  EXPECT_EQ(servo.controller().state(), servo::ServoState::kServoing);
  // w while servoing nudges s* up by 10 px; q quits.
  const Eigen::Vector2d s_star = servo.controller().desiredFeaturePx();
  applyOperatorKey(OperatorKey::kUp, servo, now);
  EXPECT_NEAR((servo.controller().desiredFeaturePx() - s_star).y(), -10.0, 1e-12);
  EXPECT_FALSE(applyOperatorKey(OperatorKey::kQuit, servo, now));
  EXPECT_EQ(parseOperatorKey("m"), OperatorKey::kManual);
  EXPECT_EQ(parseOperatorKey(" "), OperatorKey::kPause);
  EXPECT_EQ(parseOperatorKey("x"), OperatorKey::kNone);
}

TEST(EyeInHand, AManualCommandOnTheBusEntersManual) {
  EyeInHandRig rig;
  vine_lcm::manual_command_t m{};
  m.utime = 1'000'000;
  m.enable = true;
  m.heading_rate_xy[0] = 0.2;
  bus::publish(rig.bus, bus::channels::kManual, m);
  rig.bus.dispatch(0);
  rig.servo->step(1'000'000);
  EXPECT_EQ(rig.servo->controller().state(), servo::ServoState::kManual);
  vine_lcm::servo_status_t status{};
  bool got = false;
  bus::Subscription<vine_lcm::servo_status_t> sub(rig.bus, bus::channels::kServoStatus,
                                                  [&](const vine_lcm::servo_status_t& s) { status = s, got = true; });
  rig.servo->step(1'033'333);
  rig.bus.dispatch(0);
  ASSERT_TRUE(got);
  EXPECT_EQ(status.state, vine_lcm::servo_status_t::STATE_MANUAL);
  EXPECT_GT(rig.servo->output().command.setpoint_kpa.maxCoeff(), 0.0);
}

TEST(EyeInHand, ALatchedDesignationRepeatIsNotANewWaypoint) {
  EyeInHandRig rig;  // one waypoint already (the tracker's target)
  vine_lcm::designation_t d{};
  d.sequence = 5;
  d.target_id = 1;
  d.kind = vine_lcm::designation_t::KIND_OBJECT;
  for (int k = 0; k < 3; ++k) bus::publish(rig.bus, bus::channels::kDesignation, d);  // as vine-sim repeats it
  rig.bus.dispatch(0);
  EXPECT_EQ(rig.servo->controller().waypoints().size(), 2);
  d.sequence = 6;  // a new designation
  bus::publish(rig.bus, bus::channels::kDesignation, d);
  rig.bus.dispatch(0);
  EXPECT_EQ(rig.servo->controller().waypoints().size(), 3);
}

TEST(EyeInHand, TheOverlayShowsFeatureTargetErrorsAndPressures) {
  EyeInHandRig rig;
  std::int64_t now = 1'000'000;
  for (int k = 0; k < 3; ++k, now += 33'333) stepWithOwnTracker(*rig.tracker, *rig.servo, now);
  DisplayOverlay overlay = servoOverlay(*rig.servo, &rig.tracker->lastFeature());
  ASSERT_TRUE(overlay.feature_uv_px);
  EXPECT_NEAR(overlay.feature_uv_px->x(), rig.tracker->lastFeature().pixel_uv[0], 1e-12);
  ASSERT_TRUE(overlay.target_uv_px);
  EXPECT_NEAR(overlay.target_uv_px->x(), rig.camera.u0, 1e-9);  // s* = the principal point
  const auto has = [&](const std::string& text) {
    return std::any_of(overlay.lines.begin(), overlay.lines.end(),
                       [&](const std::string& line) { return line.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(has("state: servoing"));
  EXPECT_TRUE(has("error: "));
  EXPECT_TRUE(has("set-point: "));
  EXPECT_FALSE(has("measured: "));  // no VINE_PRESSURE_STATE yet
  vine_lcm::pressure_state_t p{};
  p.utime = now;
  p.measured_spam_pressure_kpa[0] = 1.25;
  bus::publish(rig.bus, bus::channels::kPressureState, p);
  rig.bus.dispatch(0);
  overlay = servoOverlay(*rig.servo, &rig.tracker->lastFeature());
  EXPECT_TRUE(has("measured: 1.25 0.00 0.00 kPa"));
}

// ---- the processes ----

std::string binary(const char* name) { return std::string(VINE_BIN_DIR) + "/" + name; }

std::string modelServoYaml() {
  std::string text = vine::testing::readFile(source("config/servo.yaml"));
  const std::string from = "jacobian: calibrated", to = "jacobian: model";
  const std::size_t at = text.find(from);
  VINE_DEMAND(at != std::string::npos);
  text.replace(at, from.size(), to);
  const std::string path = vine::testing::makeTemporaryDirectory("vine_servo_model") + "/servo_model.yaml";
  vine::testing::writeFile(path, text);
  return path;
}

TEST(ServoProcess, OnAVideoFileWritesCommandsTowardTheLight) {
  const std::string dir = vine::testing::makeTemporaryDirectory("vine_servo_process");
  const std::string csv = dir + "/commands.csv";
  const vine::testing::CommandResult r = vine::testing::runCommand(
      "cd " + std::string(VINE_SOURCE_DIR) + " && " + binary("vine-servo") + " --source video:" + video().path +
      " --config " + modelServoYaml() + " --lcm-url memq:// --record-commands " + csv);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(kFrames) + " features"), std::string::npos) << r.out;
  const io::NumericTable t = io::readNumericCsv(
      csv, {"utime_us", "sequence", "answered_frame_utime_us", "state", "p1_kpa", "p2_kpa", "p3_kpa", "angular_error_deg"});
  ASSERT_GT(t.rows(), 30u);
  const sim::Scenario s = scenario();
  Pressures last = Pressures::Zero();
  for (std::size_t row = 0; row < t.rows(); ++row) {
    for (std::size_t i = 0; i < 3; ++i) {
      ASSERT_GE(t.at(row, 4 + i), 0.0);
      ASSERT_LE(t.at(row, 4 + i), s.robot.limits.max_pressure_kpa);
      last[static_cast<int>(i)] = t.at(row, 4 + i);
    }
  }
  const KinematicsModel model(s.robot);
  EXPECT_LT(bearingToLightDeg(model, video().alpha, last), bearingToLightDeg(model, video().alpha, Pressures::Zero()) - 1.0)
      << "last set-point " << last.transpose();
}

TEST(TrackerProcess, RunsOnAnImageSequenceToItsEnd) {
  const std::string dir = vine::testing::makeTemporaryDirectory("vine_tracker_process");
  // The video's frames as an image sequence (what images:PATTERN reads).
  cv::VideoCapture capture(video().path);
  cv::Mat frame;
  int n = 0;
  while (capture.read(frame)) {
    char name[32];
    std::snprintf(name, sizeof name, "/f_%03d.png", n++);
    cv::imwrite(dir + name, frame);
  }
  ASSERT_EQ(n, kFrames);
  const vine::testing::CommandResult r = vine::testing::runCommand(
      "cd " + std::string(VINE_SOURCE_DIR) + " && " + binary("vine-tracker") + " --source 'images:" + dir +
      "/f_%03d.png' --fps 60 --lcm-url memq://");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(kFrames) + " features, 1 acquisitions"), std::string::npos) << r.out;
}

TEST(TrackerProcess, BadSourcesAndTrackersExitTwoNamingThem) {
  const std::string cd = "cd " + std::string(VINE_SOURCE_DIR) + " && ";
  struct Case {
    std::string command, message;
  };
  const std::vector<Case> cases{
      {binary("vine-tracker") + " --source webcam --lcm-url memq://", "--source: 'webcam' is not one of"},
      {binary("vine-tracker") + " --source video:/nonexistent.avi --lcm-url memq://", "video:/nonexistent.avi: no such file"},
      {binary("vine-tracker") + " --source v4l2:/dev/nonexistent_video --lcm-url memq://", "no such device"},
      {binary("vine-tracker") + " --tracker sift --lcm-url memq://", "tracker: 'sift' is not one of dot, klt, template, colour"},
      {binary("vine-tracker") + " --designate 10 --lcm-url memq://", "--designate: expected a pixel U,V, got '10'"},
      {binary("vine-tracker") + " --tracker colour --source images:frame_%04d.png --lcm-url memq://",
       "--tracker colour: needs colour frames"},
      {binary("vine-tracker") + " --tracker colour --no-colour-key --lcm-url memq://", "colour_key is off"},
      {binary("vine-tracker") + " --no-colour-key=maybe --lcm-url memq://", "--no-colour-key = maybe"},
      {binary("vine-servo") + " --source images:nopattern.png --lcm-url memq://", "printf field"},
      {binary("vine-servo") + " --display --lcm-url memq://", "--display: needs the servo's own camera"},
  };
  for (const Case& c : cases) {
    const vine::testing::CommandResult r = vine::testing::runCommand(cd + c.command);
    EXPECT_EQ(r.exit_status, 2) << c.command << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.command << "\n" << r.err;
  }
}

}  // namespace
}  // namespace vine::nodes
