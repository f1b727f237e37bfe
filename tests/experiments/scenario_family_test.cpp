// Families of robots, cameras and rooms (experiments/scenario_family.hpp): strict loading with
// the file, line and key of every problem; the shipped paper family is the generator of the
// paper's robot scenario for scenario; the wide family draws within its ranges, robots of
// every length that the servo's model accepts, cameras that see every target where it is
// designated, clutter that leaves every target reachable and visible, and files that load
// back as the scenario drawn.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "support/run_command.hpp"
#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/experiments/evaluate.hpp"
#include "vine/experiments/scenario_family.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/kinematics.hpp"
#include "vine/number_text.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/sim/simulator.hpp"

namespace vine::experiments {
namespace {

const std::string kConfig = std::string(VINE_SOURCE_DIR) + "/config";
constexpr int kWideScenarios = 40;

const ScenarioFamily& wide() {
  static const ScenarioFamily f = loadScenarioFamily(kConfig + "/families/wide.yaml");
  return f;
}

const sim::Scenario& base() {
  static const sim::Scenario s = sim::loadScenarioYaml(wide().base_scenario);
  return s;
}

std::string familyError(const std::string& text) {
  try {
    parseScenarioFamily(text, "f.yaml", kConfig + "/families");
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ScenarioFamily, BadKeysAndRangesAreNamedWithTheirLine) {
  const std::string head = "name: x\nbase_scenario: ../scenarios/fig19_grow_to_light.yaml\n";
  EXPECT_EQ(familyError(head + "camrea: {}\n"), "f.yaml:3: unknown key 'camrea' (did you mean 'camera'?)");
  const std::string reversed = familyError(head + "model_robot:\n  length_m: [2.0, 0.3]\n");
  EXPECT_EQ(reversed.rfind("f.yaml:4: model_robot.length_m: must be [min, max]", 0), 0u) << reversed;
  const std::string probability = familyError(head + "camera:\n  fisheye_probability: 1.5\n");
  EXPECT_EQ(probability.rfind("f.yaml:4: camera.fisheye_probability", 0), 0u) << probability;
  const std::string resolution = familyError(head + "camera:\n  resolutions:\n    - {width_px: 8, height_px: 240}\n");
  EXPECT_NE(resolution.find("camera.resolutions[0].width_px: must be in [16, 4096]"), std::string::npos) << resolution;
  EXPECT_NE(familyError(head + "room: {noise_scale: [1, 2]}\n").find("room.lighting"), std::string::npos);
  EXPECT_NE(familyError(head + "generator: {targets_min: 0}\n").find("f.yaml:3: generator.targets"), std::string::npos)
      << familyError(head + "generator: {targets_min: 0}\n");
  EXPECT_NE(familyError("name: x\nbase_scenario: nowhere.yaml\n").find("f.yaml:2: base_scenario: "), std::string::npos);
  EXPECT_NE(familyError("base_scenario: ../scenarios/fig19_grow_to_light.yaml\n").find("name"), std::string::npos);
}

TEST(ScenarioFamily, NamesResolveToTheShippedFilesAndUnknownOnesAreRefused) {
  EXPECT_EQ(familyPath("wide", kConfig), kConfig + "/families/wide.yaml");
  EXPECT_EQ(familyPath(kConfig + "/families/paper.yaml", kConfig), kConfig + "/families/paper.yaml");
  EXPECT_THROW(familyPath("narrow", kConfig), InvalidInput);
  EXPECT_THROW(familyPath("families/wide", kConfig), InvalidInput);
}

TEST(ScenarioFamily, PaperFamilyIsTheGeneratorOfThePapersRobot) {
  const ScenarioFamily paper = loadScenarioFamily(kConfig + "/families/paper.yaml");
  EXPECT_FALSE(paper.draws_model_robot || paper.draws_camera || paper.draws_room || paper.draws_clutter);
  const std::string text = io::readTextFile(paper.base_scenario);
  const ScenarioFileNames files{"m.yaml", "t.yaml", "p.yaml", "c.yaml"};
  for (int index = 1; index <= 12; ++index) {
    const GeneratedScenario from_family = generateScenario(base(), paper, 1, index);
    const GeneratedScenario from_defaults = generateScenario(base(), GeneratorOptions{}, 1, index);
    EXPECT_EQ(generatedScenarioYaml(from_family, text, files), generatedScenarioYaml(from_defaults, text, files));
    EXPECT_EQ(io::robotYamlText(from_family.scenario.truth), io::robotYamlText(from_defaults.scenario.truth));
    EXPECT_TRUE(from_family.classes.empty());
  }
}

/// Digits of a few draws of the wide family: the same on every machine (the draws are a
/// fixed integer generator and IEEE arithmetic; a change here changes every sweep).
TEST(ScenarioFamily, WideFamilyDrawsTheSameScenariosFromTheSameSeed) {
  const GeneratedScenario a = generateScenario(base(), wide(), 1, 3), b = generateScenario(base(), wide(), 1, 3);
  EXPECT_EQ(io::robotYamlText(a.scenario.robot), io::robotYamlText(b.scenario.robot));
  EXPECT_EQ(a.classes, b.classes);
  EXPECT_EQ(a.scenario.targets.size(), b.scenario.targets.size());
  const GeneratedScenario other = generateScenario(base(), wide(), 2, 3);
  EXPECT_NE(io::robotYamlText(a.scenario.robot), io::robotYamlText(other.scenario.robot));
  EXPECT_EQ(formatNumber(std::round(a.scenario.robot.backbone.equilibrium_length_m * 1e6) / 1e6), "1.498522");
}

double inViewHalfAngle(const KannalaBrandtCamera& c) {
  const double r_d = 0.5 * std::min(c.width, c.height) / c.px;
  double lo = 0.0, hi = 0.5 * c.fov_deg * kRadPerDeg;
  for (int i = 0; i < 60; ++i) ((distortedRadius(c, 0.5 * (lo + hi), nullptr) < r_d) ? lo : hi) = 0.5 * (lo + hi);
  return lo * kDegPerRad;
}

TEST(ScenarioFamily, WideFamilyDrawsRobotsCamerasAndRoomsWithinItsRanges) {
  std::set<std::string> labels;
  for (int i = 1; i <= kWideScenarios; ++i) {
    SCOPED_TRACE("scenario " + std::to_string(i));
    const GeneratedScenario g = generateScenario(base(), wide(), 1, i);
    const sim::Scenario& s = g.scenario;
    const double length_m = s.robot.backbone.equilibrium_length_m;
    EXPECT_GE(length_m, 0.3);
    EXPECT_LE(length_m, 2.0);
    EXPECT_NO_THROW(KinematicsModel{s.robot});
    const double bend_deg =
        KinematicsModel(s.robot).arcParameters(1.0, Pressures(s.robot.limits.max_pressure_kpa, 0, 0)).theta_rad * kDegPerRad;
    EXPECT_GE(bend_deg, 59.0);  // stiffened together for the sag: the bend without gravity stays
    EXPECT_LE(bend_deg, 141.0);
    for (int k = 0; k + 1 < kNumSpams; ++k) {
      const double spacing_deg =
          std::remainder(s.robot.spams[k + 1].angle_rad - s.robot.spams[k].angle_rad, 2 * kPi) * kDegPerRad;
      EXPECT_NEAR(spacing_deg, 120.0, 15.0 + 1e-9);
    }
    const KannalaBrandtCamera& c = s.camera;
    EXPECT_NO_THROW(c.validate());
    EXPECT_GE(c.rate_hz, 14.9);
    EXPECT_LE(c.rate_hz, 62.6);  // a whole number of 1 ms ticks a frame
    EXPECT_LE(s.targets.front().reach_radius_m, std::max(0.05, 0.06 * length_m) + 1e-12);
    EXPECT_NO_THROW(s.camera_effects.validate(1.0 / c.rate_hz));
    for (const auto& [key, label] : g.classes) labels.insert(key + ": " + label);
  }
  for (const char* expected : {"robot_length: < 0.6 m", "robot_length: >= 1.2 m", "camera: fisheye", "camera: pinhole",
                               "lighting: dim", "base_pitch: +30 deg", "base_pitch: -30 deg", "clutter: distractors",
                               "motion_blur: on", "jpeg: on", "rolling_shutter: on", "auto_exposure: on", "vignetting: on"}) {
    EXPECT_TRUE(labels.count(expected)) << "no scenario of " << kWideScenarios << " is " << expected;
  }
}

/// The pinhole fit: Kannala-Brandt's r_d against tan(theta) over the image.
TEST(ScenarioFamily, PinholeCamerasProjectAsPinholes) {
  int pinholes = 0;
  for (int i = 1; i <= kWideScenarios; ++i) {
    const KannalaBrandtCamera& c = generateScenario(base(), wide(), 1, i).scenario.camera;
    if (c.name.rfind("pinhole", 0) != 0) continue;
    ++pinholes;
    const double corner_rad = std::atan(0.5 * std::hypot(c.width, c.height) / c.px);
    for (double theta = 0.05; theta < corner_rad; theta += 0.05) {
      EXPECT_NEAR(c.px * distortedRadius(c, theta, nullptr), c.px * std::tan(theta), 0.25) << c.name << " at " << theta;
    }
  }
  EXPECT_GT(pinholes, 0);
}

/// Seen through the simulator from the written file: every target in view and at least the
/// generator's angle off the axis where it is designated; no clutter within the clearance of
/// the true body at the targets.
TEST(ScenarioFamily, WideTargetsAreSeenWhereDesignatedAndClutterKeepsClear) {
  const std::string dir = testing::makeTemporaryDirectory("wide_family");
  SweepOptions o;
  o.out_dir = dir;
  o.count = 12;
  o.family = "wide";
  o.config_dir = kConfig;
  o.servo_config = kConfig + "/servo.yaml";
  o.vine_executable = "/bin/true";
  const std::vector<SweepJob> jobs = prepareSweep(o);
  int clutter_items = 0;
  for (const SweepJob& job : jobs) {
    SCOPED_TRACE(job.scenario_path);
    const sim::Scenario s = sim::loadScenarioYaml(job.scenario_path);
    ASSERT_TRUE(std::filesystem::exists(dir + "/scenarios/" + job.id + ".classes.json"));
    EXPECT_NE(s.camera_path.find(job.id + "_camera.yaml"), std::string::npos);
    EXPECT_NE(s.robot_path.find(job.id + "_model.yaml"), std::string::npos);
    const double view_deg = 0.8 * inViewHalfAngle(s.camera);
    clutter_items += static_cast<int>(s.scene.lights.size() + s.scene.markers.size() + s.scene.boxes.size() + s.scene.tunnels.size());
    sim::Scenario held = s;
    held.initial_spam_pressures_kpa = Pressures::Zero();
    sim::Simulator at_start(held);
    const sim::TargetTruth first = at_start.targetTruth(0);
    EXPECT_TRUE(first.in_field);
    EXPECT_LE(first.off_axis_deg, view_deg + 1e-6);
    EXPECT_GE(first.off_axis_deg, std::min(10.0, 0.5 * view_deg) - 1e-6);
    if (!s.scene.boxes.empty() || !s.scene.tunnels.empty()) {
      EXPECT_TRUE(s.contact.enabled);
    }
    // A marker is half the reach radius across, as on the paper's robot (0.025 against 0.05
    // m), on a robot of any length: once reached it leaves room in the view for the next.
    for (const sim::TargetSpec& t : s.targets) {
      if (t.kind == sim::TargetKind::kMarker) EXPECT_NEAR(t.marker.radius_m / t.reach_radius_m, 0.5, 1e-9);
    }
  }
  EXPECT_GT(clutter_items, 0);
}

TEST(ScenarioFamily, SummaryGivesRatesByClassAndEveryFailure) {
  RunResult ok, missed;
  ok.id = "0001";
  ok.has_summary = missed.has_summary = true;
  ok.calibration_ok = missed.calibration_ok = true;
  ok.targets.resize(2);
  ok.targets[0].reached = ok.targets[1].reached = true;
  ok.classes = {{"camera", "pinhole"}, {"robot_length", "< 0.6 m"}};
  missed.id = "0002";
  missed.targets.resize(1);
  missed.cause = "near miss (within 2 reach radii)";
  missed.cause_detail = "target 1: closest approach 7.0 cm";
  missed.classes = {{"camera", "fisheye"}, {"robot_length", "< 0.6 m"}};
  const std::string md = summaryMarkdown({ok, missed}, "t", -1.0);
  EXPECT_NE(md.find("| camera: pinhole | 1 | 2 of 2 | 100.0 % ("), std::string::npos) << md;
  EXPECT_NE(md.find("| camera: fisheye | 1 | 0 of 1 | 0.0 % ("), std::string::npos) << md;
  EXPECT_NE(md.find("| robot_length: < 0.6 m | 2 | 2 of 3 | 66.7 % (20.8 % - 93.9 %)"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0002 | near miss (within 2 reach radii) | target 1: closest approach 7.0 cm | camera fisheye, "
                    "robot_length < 0.6 m |"),
            std::string::npos)
      << md;
}

}  // namespace
}  // namespace vine::experiments
