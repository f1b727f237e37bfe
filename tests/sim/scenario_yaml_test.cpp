// Scenario, physics and camera files: every shipped file loads and runs; bad files fail
// with the file and the key named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "sim_test_support.hpp"
#include "support/test_helpers.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/io/csv.hpp"
#include "vine/sim/scenario_yaml.hpp"

namespace vine::sim {
namespace {

using testing::configPath;

std::vector<std::string> shippedScenarioFiles() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(configPath("scenarios"))) {
    // Names starting with '_' are scratch files, not shipped scenarios.
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() == ".yaml" && name[0] != '_') files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The scenarios are all there, load strictly and run.
TEST(ScenarioFiles, EveryShippedScenarioLoadsAndRuns) {
  const std::vector<std::string> files = shippedScenarioFiles();
  for (const char* required : {"fig17_step_15deg", "fig19_grow_to_light", "fig1_two_targets", "fig20_obstacle_waypoint",
                               "fig15_growth_1p24kpa", "fig16_bode_30in", "fig16_bode_46in", "fig16_bode_66in",
                               "fig16_bode_91in"}) {
    EXPECT_TRUE(std::any_of(files.begin(), files.end(), [&](const std::string& f) {
      return std::filesystem::path(f).stem() == required;
    })) << required;
  }
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const Scenario s = sim::loadScenarioYaml(file);
    EXPECT_EQ(s.name, std::filesystem::path(file).stem().string());
    EXPECT_GT(s.duration_s, 0.0);
    Simulator sim(s);
    sim.step(0.05);
    EXPECT_TRUE(sim.groundTruth().shape.converged);
    for (std::size_t i = 0; i < s.targets.size(); ++i) EXPECT_TRUE(std::isfinite(sim.targetTruth(i).off_axis_deg));
  }
}

/// Writes `text` as a scenario next to the shipped ones (so that its relative paths work).
class BadScenario : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    path_ = configPath("scenarios/_test_bad_" + std::to_string(::getpid()) + ".yaml.tmp");
    std::ofstream(path_) << text;
    return path_;
  }
  void TearDown() override { std::filesystem::remove(path_); }

  static std::string base() { return io::readTextFile(configPath("scenarios/fig17_step_15deg.yaml")); }

  /// The error of loading `text`: it must name this file (with a line) and `key`.
  void expectError(const std::string& text, const std::string& key, const std::string& words) {
    const std::string file = write(text);
    try {
      sim::loadScenarioYaml(file);
      ADD_FAILURE() << "no error for " << key;
    } catch (const InvalidInput& e) {
      const std::string message = e.what();
      EXPECT_TRUE(std::regex_search(message, std::regex("^" + std::regex_replace(file, std::regex("[.^$|()\\[\\]{}*+?\\\\]"), "\\$&") + ":[0-9]+: ")))
          << message;
      EXPECT_NE(message.find(key), std::string::npos) << message;
      EXPECT_NE(message.find(words), std::string::npos) << message;
    }
  }

 private:
  std::string path_;
};

TEST_F(BadScenario, UnknownKeyIsNamed) {
  expectError(base() + "colour: red\n", "'colour'", "unknown key");
  expectError(std::regex_replace(base(), std::regex("rate_per_s: 0.0"), "rate_per_s: 0.0, speed: 2"), "growth.speed", "unknown key");
  expectError(std::regex_replace(base(), std::regex("switch_at_s: 1.0"), "switch_at: 1.0"), "targets[0].switch_at", "unknown key");
}

TEST_F(BadScenario, MissingRobotIsNamed) {
  expectError(std::regex_replace(base(), std::regex("robot: \\.\\./robot\\.yaml[^\\n]*\\n"), ""), "'robot'", "missing key");
  // A robot file that does not exist: the scenario's key and the missing file are named.
  expectError(std::regex_replace(base(), std::regex("robot: \\.\\./robot\\.yaml"), "robot: ../no_such_robot.yaml"),
              "robot: in '../no_such_robot.yaml'", "no_such_robot.yaml");
}

TEST_F(BadScenario, NegativeDurationIsNamed) {
  expectError(std::regex_replace(base(), std::regex("duration_s: 6.0"), "duration_s: -1.0"), "duration_s", "must be finite and >= 0");
}

TEST_F(BadScenario, OtherValuesAreCheckedWithTheirKeys) {
  expectError(std::regex_replace(base(), std::regex("kind: light, position_m: \\[0.0, 0.0"), "kind: lamp, position_m: [0.0, 0.0"),
              "targets[0].kind", "'light', 'marker' or 'point'");
  expectError(std::regex_replace(base(), std::regex("initial_alpha: 1.0"), "initial_alpha: 1.5"), "growth.initial_alpha", "alpha_max");
  expectError(std::regex_replace(base(), std::regex("checker_m: 0.25"), "checker_m: -0.25"), "scene.planes[0].checker_m", ">= 0");
  expectError(std::regex_replace(base(), std::regex("seed: 17"), "seed: 1.5"), "seed", "integer");
}

// The contact block: read when present, each key validated with file, line and key.
TEST_F(BadScenario, ContactKeysAreChecked) {
  const std::string file = write(base() + "contact: {enabled: true, friction: 0.2, stiffness_n_per_m: 3000, slip_m: 0.001,\n"
                                          "          tunnel_wall_m: 0.002, samples_per_segment: 3}\n");
  const Scenario s = sim::loadScenarioYaml(file);
  EXPECT_TRUE(s.contact.enabled);
  EXPECT_EQ(s.contact.friction, 0.2);
  EXPECT_EQ(s.contact.stiffness_n_per_m, 3000.0);
  EXPECT_EQ(s.contact.slip_m, 0.001);
  EXPECT_EQ(s.contact.tunnel_wall_m, 0.002);
  EXPECT_EQ(s.contact.samples_per_segment, 3);
  EXPECT_FALSE(sim::loadScenarioYaml(configPath("scenarios/fig17_step_15deg.yaml")).contact.enabled);  // off by default
  expectError(base() + "contact: {enabled: true, friction: -0.1}\n", "contact.friction", ">= 0");
  expectError(base() + "contact: {enabled: true, stiffness_n_per_m: 0}\n", "contact.stiffness_n_per_m", "> 0");
  expectError(base() + "contact: {slip_m: 0.5}\n", "contact.slip_m", "(0, 0.01]");
  expectError(base() + "contact: {tunnel_wall_m: .nan}\n", "contact.tunnel_wall_m", "finite");
  expectError(base() + "contact: {samples_per_segment: 0}\n", "contact.samples_per_segment", "1..8");
  expectError(base() + "contact: {enabled: true, stifness_n_per_m: 10}\n", "contact.stifness_n_per_m", "unknown key");
  expectError(base() + "contact: {enabled: maybe}\n", "contact.enabled", "");
}

// The camera_effects block: absent is all off; written by scenarioBlockYaml, it reads
// back to the same struct; each key is validated with file, line and key.
TEST_F(BadScenario, CameraEffectsRoundTripAndAreChecked) {
  const CameraEffects off = sim::loadScenarioYaml(configPath("scenarios/fig17_step_15deg.yaml")).camera_effects;
  EXPECT_EQ(off.exposure_s, 0.0);
  EXPECT_EQ(off.motion_blur_samples, 1);
  EXPECT_EQ(off.vignetting, 0.0);
  EXPECT_FALSE(off.auto_exposure);
  EXPECT_EQ(off.jpeg_quality, 0);
  EXPECT_EQ(off.rolling_shutter_readout_s, 0.0);
  CameraEffects on;
  on.exposure_s = 0.0125;
  on.motion_blur_samples = 6;
  on.vignetting = 0.35;
  on.auto_exposure = true;
  on.auto_exposure_time_constant_s = 0.3;
  on.auto_exposure_target_dn = 96.5;
  on.jpeg_quality = 70;
  on.rolling_shutter_readout_s = 1.0 / 45.0;  // not a short decimal: round-trip precision
  const std::string text = sim::scenarioBlockYaml(on);
  EXPECT_EQ(text.rfind("camera_effects:\n", 0), 0u) << text;
  const CameraEffects back = sim::loadScenarioYaml(write(base() + text)).camera_effects;
  EXPECT_EQ(back.exposure_s, on.exposure_s);
  EXPECT_EQ(back.motion_blur_samples, on.motion_blur_samples);
  EXPECT_EQ(back.vignetting, on.vignetting);
  EXPECT_EQ(back.auto_exposure, on.auto_exposure);
  EXPECT_EQ(back.auto_exposure_time_constant_s, on.auto_exposure_time_constant_s);
  EXPECT_EQ(back.auto_exposure_target_dn, on.auto_exposure_target_dn);
  EXPECT_EQ(back.jpeg_quality, on.jpeg_quality);
  EXPECT_EQ(back.rolling_shutter_readout_s, on.rolling_shutter_readout_s);
  EXPECT_EQ(sim::scenarioBlockYaml(back), text);

  const auto block = [](const std::string& keys) { return base() + "camera_effects: {" + keys + "}\n"; };
  expectError(block("exposure: 0.01"), "camera_effects.exposure", "unknown key");
  expectError(block("exposure_s: -0.001"), "camera_effects.exposure_s", "[0, 1 / camera rate_hz]");
  expectError(block("exposure_s: 0.05"), "camera_effects.exposure_s", "frame period");  // the camera runs at 30 Hz
  expectError(block("motion_blur_samples: 0"), "camera_effects.motion_blur_samples", "1..64");
  expectError(block("motion_blur_samples: 2.5, exposure_s: 0.01"), "camera_effects.motion_blur_samples", "integer");
  expectError(block("motion_blur_samples: 8"), "camera_effects.motion_blur_samples", "when exposure_s is 0");
  expectError(block("vignetting: 1.0"), "camera_effects.vignetting", "[0, 1)");
  expectError(block("vignetting: .nan"), "camera_effects.vignetting", "finite");
  expectError(block("auto_exposure: yes please"), "camera_effects.auto_exposure", "");
  expectError(block("auto_exposure_time_constant_s: 0"), "camera_effects.auto_exposure_time_constant_s", "> 0");
  expectError(block("auto_exposure_target_dn: 255"), "camera_effects.auto_exposure_target_dn", "(0, 255)");
  expectError(block("jpeg_quality: 101"), "camera_effects.jpeg_quality", "0..100");
  expectError(block("rolling_shutter_readout_s: 0.04"), "camera_effects.rolling_shutter_readout_s", "[0, 1 / camera rate_hz]");
}

// A point of the scene (Fig. 18's tunnel entrance): nothing of its own is drawn, so it has no
// appearance keys and cannot be hidden.
TEST_F(BadScenario, APointTargetHasNoAppearanceAndCannotBeHidden) {
  const auto with = [](const std::string& keys) {
    return std::regex_replace(base(), std::regex("kind: light, position_m: \\[0.0, 0.0, 1.9200\\]"),
                              "kind: point, position_m: [0.0, 0.0, 1.9200]" + keys);
  };
  const Scenario s = sim::loadScenarioYaml(write(with("")));
  EXPECT_EQ(s.targets[0].kind, sim::TargetKind::kPoint);
  EXPECT_EQ(s.targets[1].kind, sim::TargetKind::kLight);
  expectError(with(", radius_m: 0.01"), "targets[0].radius_m", "unknown key");
  expectError(with(", hidden_intervals: [{from_s: 1.0, to_s: 2.0}]"), "targets[0].hidden_intervals", "cannot be hidden");
}

TEST_F(BadScenario, HiddenIntervalsAreChecked) {
  const auto with = [](const std::string& intervals) {
    return std::regex_replace(base(), std::regex("switch_at_s: 1.0"), "switch_at_s: 1.0, hidden_intervals: " + intervals);
  };
  expectError(with("[{from_s: 2.0, to_s: 1.0}]"), "targets[0].hidden_intervals[0].to_s", "must be > from_s");
  expectError(with("[{from_s: -1.0, to_s: 1.0}]"), "targets[0].hidden_intervals[0].from_s", ">= 0");
  expectError(with("[{from_s: 1.0, to_s: 3.0}, {from_s: 2.0, to_s: 4.0}]"), "targets[0].hidden_intervals[1].from_s",
              "not overlap");
  expectError(with("[{from_s: 1.0, until_s: 3.0}]"), "targets[0].hidden_intervals[0]", "to_s");
  const std::string file = write(with("[{from_s: 1.0, to_s: 3.0}, {from_s: 5.0, to_s: 6.5}]"));
  const Scenario s = sim::loadScenarioYaml(file);
  ASSERT_EQ(s.targets[0].hidden_intervals.size(), 2u);
  EXPECT_FALSE(s.targets[0].hiddenAt(0.999));
  EXPECT_TRUE(s.targets[0].hiddenAt(1.0));
  EXPECT_FALSE(s.targets[0].hiddenAt(3.0));
  EXPECT_TRUE(s.targets[0].hiddenAt(6.0));
  EXPECT_TRUE(s.targets[1].hidden_intervals.empty());
}

// The physics file is strict too, with its own file name in the message.
TEST(PhysicsFile, ErrorsNameFileAndKey) {
  const std::string good = io::readTextFile(configPath("robots/paper_physics.yaml"));
  EXPECT_NO_THROW(sim::parsePhysicsYaml(good, "physics.yaml"));
  const auto error = [&](const std::string& text) {
    try {
      sim::parsePhysicsYaml(text, "physics.yaml");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(std::regex_replace(good, std::regex("segments: 16"), "segments: 0")).find("physics.yaml:4: segments"),
            std::string::npos);
  EXPECT_NE(error(std::regex_replace(good, std::regex("tip_kg: 0.004"), "tip_kg: 0.004\n  camera_kg: 1")).find("unknown key 'mass.camera_kg'"),
            std::string::npos);
  EXPECT_NE(error(std::regex_replace(good, std::regex("    regulator_band_kpa: 0.25[^\\n]*\\n"), "")).find("missing key 'pneumatics.spam.regulator_band_kpa'"),
            std::string::npos);
}

// The camera YAML and the ViSP XML file describe the same camera; writing and reading a
// ViSP XML file returns it unchanged; camera errors name file and key.
TEST(CameraFiles, YamlAndVispXmlAgree) {
  const KannalaBrandtCamera yaml = visp::loadCamera(configPath("cameras/tip_fisheye_170.yaml"));
  const KannalaBrandtCamera via_xml = visp::loadCamera(configPath("cameras/tip_fisheye_170_visp.yaml"));
  const KannalaBrandtCamera xml = visp::loadCamera(configPath("cameras/tip_fisheye_170.xml"));
  for (const KannalaBrandtCamera* c : {&via_xml, &xml}) {
    EXPECT_EQ(c->width, yaml.width);
    EXPECT_EQ(c->height, yaml.height);
    EXPECT_DOUBLE_EQ(c->px, yaml.px);
    EXPECT_DOUBLE_EQ(c->py, yaml.py);
    EXPECT_DOUBLE_EQ(c->u0, yaml.u0);
    EXPECT_DOUBLE_EQ(c->v0, yaml.v0);
    for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(c->kb_coefficients[k], yaml.kb_coefficients[k]);
  }
  const std::string tmp = (std::filesystem::temp_directory_path() / ("vine_cam_" + std::to_string(::getpid()) + ".xml")).string();
  visp::writeCameraXml(yaml, tmp);
  const KannalaBrandtCamera back = visp::loadCameraXml(tmp, yaml.name);
  std::filesystem::remove(tmp);
  EXPECT_DOUBLE_EQ(back.px, yaml.px);
  EXPECT_DOUBLE_EQ(back.kb_coefficients[1], yaml.kb_coefficients[1]);
  const auto error = [](const std::string& text) {
    try {
      visp::parseCameraYaml(text, "cam.yaml", ".");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string good = io::readTextFile(configPath("cameras/tip_fisheye_170.yaml"));
  EXPECT_NE(error(std::regex_replace(good, std::regex("px: 213.07"), "px: -1")).find("cam.yaml:12: px"), std::string::npos);
  EXPECT_NE(error(good + "gain: 2\n").find("unknown key 'gain'"), std::string::npos);
  EXPECT_NE(error(std::regex_replace(good, std::regex("fov_deg: 170"), "fov_deg: 190")).find("fov_deg"), std::string::npos);
}

}  // namespace
}  // namespace vine::sim
