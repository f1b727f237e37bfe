// The scenario generator of `vine evaluate` (experiments/scenario_generator.hpp): draws
// within the stated ranges, targets the TRUE robot reaches and sees off its axis (checked
// through the simulator itself on the written file), the same scenario for the same seed
// and index, and files that load back as the scenario drawn.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "support/run_command.hpp"
#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/experiments/scenario_generator.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/sim/simulator.hpp"

namespace vine::experiments {
namespace {

const std::string kBase = std::string(VINE_SOURCE_DIR) + "/config/scenarios/fig19_grow_to_light.yaml";
constexpr int kScenarios = 24;

const sim::Scenario& base() {
  static const sim::Scenario s = sim::loadScenarioYaml(kBase);
  return s;
}

/// Writes the generated scenario as `vine evaluate` does and loads it back.
sim::Scenario writtenAndLoaded(const GeneratedScenario& g, const std::string& dir) {
  std::filesystem::create_directories(dir + "/files");
  const ScenarioFileNames files{"files/model.yaml", "files/truth.yaml", "files/physics.yaml", "files/camera.yaml"};
  io::writeTextFileAtomically(dir + "/files/model.yaml", io::readTextFile(base().robot_path));
  io::writeTextFileAtomically(dir + "/files/physics.yaml", io::readTextFile(base().physics_path));
  io::writeTextFileAtomically(dir + "/files/camera.yaml", io::readTextFile(base().camera_path));
  io::writeRobotYaml(g.scenario.truth, dir + "/files/truth.yaml");
  io::writeTextFileAtomically(dir + "/scenario.yaml", generatedScenarioYaml(g, io::readTextFile(kBase), files));
  return sim::loadScenarioYaml(dir + "/scenario.yaml");
}

/// The simulator's own view of target k with the true robot held at (alpha, p).
sim::TargetTruth seenFrom(sim::Scenario s, std::size_t k, double alpha, const Pressures& p) {
  s.growth.initial_alpha = alpha;
  s.initial_spam_pressures_kpa = p;
  sim::Simulator sim(s);
  return sim.targetTruth(k);
}

TEST(ScenarioGenerator, DrawsWithinTheStatedRanges) {
  const GeneratorOptions o;
  int lights = 0, markers = 0, hidden = 0;
  for (int i = 1; i <= kScenarios; ++i) {
    const GeneratedScenario g = generateScenario(base(), o, 1, i);
    const RobotParameters& model = base().robot;
    const RobotParameters& truth = g.scenario.truth;
    EXPECT_NEAR(truth.backbone.axial_stiffness_n_per_m / model.backbone.axial_stiffness_n_per_m, 1.0, 0.2 + 1e-12);
    EXPECT_NEAR(truth.backbone.bending_stiffness_nm_per_rad / model.backbone.bending_stiffness_nm_per_rad, 1.0, 0.2 + 1e-12);
    EXPECT_NEAR(truth.backbone.equilibrium_length_m / model.backbone.equilibrium_length_m, 1.0, 0.02 + 1e-12);
    for (int s = 0; s < kNumSpams; ++s) {
      EXPECT_NEAR(truth.spams[s].stiffness_per_kpa_n_per_m / model.spams[s].stiffness_per_kpa_n_per_m, 1.0, 0.2 + 1e-12);
      EXPECT_NEAR((truth.spams[s].angle_rad - model.spams[s].angle_rad) / kRadPerDeg, 0.0, 8.0 + 1e-9);
      EXPECT_NEAR(truth.spams[s].equilibrium_length_m / model.spams[s].equilibrium_length_m, 1.0, 0.02 + 1e-12);
    }
    const sim::Scenario& s = g.scenario;
    EXPECT_GE(s.growth.initial_alpha, 0.15);
    EXPECT_LE(s.growth.initial_alpha, 0.7);
    EXPECT_GE(s.growth.rate_per_s, o.growth_rate_min_per_s);
    EXPECT_LE(s.growth.rate_per_s, o.growth_rate_max_per_s);
    EXPECT_LE(std::abs(s.spin.rate_deg_per_s), 10.0);
    EXPECT_GE(s.spin.random_walk_deg_per_sqrt_s, 0.0);
    EXPECT_GE(s.targets.size(), 1u);
    EXPECT_LE(s.targets.size(), 3u);
    EXPECT_LE(static_cast<int>(s.targets.size()), g.targets_drawn);
    EXPECT_TRUE(s.effects.gravity && s.effects.tip_mass && s.effects.spam_saturation && s.effects.hysteresis);
    for (std::size_t k = 0; k < s.targets.size(); ++k) {
      (s.targets[k].kind == sim::TargetKind::kLight ? lights : markers)++;
      hidden += !s.targets[k].hidden_intervals.empty();
      EXPECT_EQ(s.targets[k].switch_rule, k + 1 < s.targets.size() ? sim::SwitchRule::kWhenReached : sim::SwitchRule::kNone);
    }
  }
  EXPECT_GT(lights, 0);
  EXPECT_GT(markers, 0);
  EXPECT_GT(hidden, 0) << "no scenario of " << kScenarios << " has a hidden interval";
}

TEST(ScenarioGenerator, TargetsAreReachedAndSeenOffAxisByTheTrueRobotInTheWrittenFile) {
  const GeneratorOptions o;
  const std::string dir = testing::makeTemporaryDirectory("generator");
  for (int i = 1; i <= kScenarios / 2; ++i) {  // a simulator per target: the slower check
    const GeneratedScenario g = generateScenario(base(), o, 7, i);
    const sim::Scenario loaded = writtenAndLoaded(g, dir + "/" + std::to_string(i));
    ASSERT_EQ(loaded.targets.size(), g.targets.size());
    double alpha = loaded.growth.initial_alpha;
    Pressures p = Pressures::Zero();
    const double grown = loaded.growth.initial_alpha + loaded.growth.rate_per_s * (loaded.growth.stop_s - loaded.growth.start_s);
    for (std::size_t k = 0; k < g.targets.size(); ++k) {
      const DrawnTarget& t = g.targets[k];
      SCOPED_TRACE("scenario " + std::to_string(i) + ", target " + std::to_string(k + 1));
      // Seen from where it is designated, at least 10 deg off the camera's axis and in view:
      // the first from the start (the simulator's camera), each next one as the tip enters
      // the reach sphere of the one before, coming at it from where that was designated.
      if (k == 0) {
        const sim::TargetTruth designated = seenFrom(loaded, k, alpha, p);
        EXPECT_TRUE(designated.in_field);
        EXPECT_NEAR(designated.off_axis_deg, t.off_axis_deg, 1e-6);
      } else {
        const Eigen::Vector3d reached = loaded.targets[k - 1].position_m;
        const Eigen::Vector3d axis = reached - t.p_DesignationTip_Base;
        EXPECT_NEAR(axis.norm(), o.reach_radius_m, 1e-9);
        const Eigen::Vector3d came = reached - g.targets[k - 1].p_DesignationTip_Base;
        EXPECT_NEAR(axis.normalized().dot(came.normalized()), 1.0, 1e-9);
        const Eigen::Vector3d bearing = (loaded.targets[k].position_m - t.p_DesignationTip_Base).normalized();
        EXPECT_NEAR(std::acos(bearing.dot(axis.normalized())) / kRadPerDeg, t.off_axis_deg, 1e-6);
        // Beside the reached target, not behind it: a marker at the reach radius hides what
        // lies within its angular radius (plus the generator's 5 deg margin).
        const sim::TargetSpec& before = loaded.targets[k - 1];
        const double radius_m = before.kind == sim::TargetKind::kLight ? before.light.radius_m : before.marker.radius_m;
        EXPECT_GE(t.off_axis_deg, std::asin(radius_m / o.reach_radius_m) / kRadPerDeg + 5.0 - 1e-6);
      }
      EXPECT_GE(t.off_axis_deg, o.min_off_axis_deg);
      EXPECT_LE(t.off_axis_deg, o.max_off_axis_deg);
      // Reached: the true robot (the simulator's, from the file) at the drawn configuration
      // puts its tip on the target, within the limits and the growth the scenario commands.
      EXPECT_LE(t.pressures_kpa.maxCoeff(), loaded.truth.limits.max_pressure_kpa);
      EXPECT_GE(t.pressures_kpa.minCoeff(), 0.0);
      EXPECT_LE(t.alpha, std::min(grown, loaded.truth.limits.alpha_max) + 1e-9);
      EXPECT_GT(t.alpha, alpha);
      EXPECT_LT(t.expected_time_s, loaded.duration_s);
      EXPECT_LT(seenFrom(loaded, k, t.alpha, t.pressures_kpa).distance_from_tip_m, 1e-6);
      alpha = t.alpha;
      p = t.pressures_kpa;
    }
  }
}

TEST(ScenarioGenerator, SameSeedAndIndexSameScenarioOthersDiffer) {
  const GeneratorOptions o;
  const std::string text = io::readTextFile(kBase);
  const ScenarioFileNames files{"m.yaml", "t.yaml", "p.yaml", "c.yaml"};
  auto yaml = [&](std::uint64_t seed, int index) {
    return generatedScenarioYaml(generateScenario(base(), o, seed, index), text, files) +
           io::robotYamlText(generateScenario(base(), o, seed, index).scenario.truth);
  };
  EXPECT_EQ(yaml(1, 5), yaml(1, 5));
  EXPECT_NE(yaml(1, 5), yaml(1, 6));
  EXPECT_NE(yaml(1, 5), yaml(2, 5));
}

TEST(ScenarioGenerator, WrittenFileLoadsAsTheScenarioDrawn) {
  const GeneratedScenario g = generateScenario(base(), GeneratorOptions{}, 3, 2);
  const sim::Scenario loaded = writtenAndLoaded(g, testing::makeTemporaryDirectory("generator_file"));
  const sim::Scenario& s = g.scenario;
  EXPECT_EQ(loaded.name, s.name);
  EXPECT_EQ(loaded.seed, s.seed);
  EXPECT_EQ(loaded.duration_s, s.duration_s);
  EXPECT_EQ(loaded.truth.backbone.axial_stiffness_n_per_m, s.truth.backbone.axial_stiffness_n_per_m);
  EXPECT_NEAR(loaded.truth.spams[1].angle_rad, s.truth.spams[1].angle_rad, 1e-12);
  EXPECT_EQ(loaded.growth.initial_alpha, s.growth.initial_alpha);
  EXPECT_EQ(loaded.growth.stop_s, s.growth.stop_s);
  EXPECT_EQ(loaded.spin.rate_deg_per_s, s.spin.rate_deg_per_s);
  for (std::size_t k = 0; k < s.targets.size(); ++k) {
    EXPECT_EQ(loaded.targets[k].position_m, s.targets[k].position_m);
    EXPECT_EQ(loaded.targets[k].kind, s.targets[k].kind);
    EXPECT_EQ(loaded.targets[k].hidden_intervals.size(), s.targets[k].hidden_intervals.size());
  }
  EXPECT_TRUE(loaded.scene.boxes.empty());  // nothing to hide a target
  EXPECT_EQ(loaded.scene.planes.size(), base().scene.planes.size());
  EXPECT_EQ(loaded.base_pose.R_WorldBase, base().base_pose.R_WorldBase);
}

TEST(ScenarioGenerator, BadOptionsNameTheField) {
  GeneratorOptions o;
  o.targets_min = 0;
  try {
    generateScenario(base(), o, 1, 1);
    FAIL() << "accepted targets_min = 0";
  } catch (const vine::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("generator.targets"), std::string::npos) << e.what();
  }
  GeneratorOptions impossible;
  impossible.max_pressure_fraction = 0.001;  // no bend: no target 40 deg off the axis
  impossible.min_off_axis_deg = 40.0;
  impossible.max_off_axis_deg = 45.0;
  impossible.max_draws_per_target = 5;
  EXPECT_THROW(generateScenario(base(), impossible, 1, 1), vine::InvalidInput);
}

}  // namespace
}  // namespace vine::experiments
