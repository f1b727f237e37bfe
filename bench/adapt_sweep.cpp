// vine_adapt_sweep: the comparisons for the online Jacobian and the spin estimate, on
// lockstep runs with the same seeds (not a timed benchmark: a closed-loop sweep, kept out of
// ctest). Until `vine evaluate` lands, the runs are the shipped closed-loop scenarios and
// randomized variants of Fig. 19 drawn here:
//   - the true robot around the controller's model: each stiffness x U(0.8, 1.2), sPAM
//     angles + U(-8, 8) deg, equilibrium lengths x U(0.98, 1.02);
//   - start alpha U(0.3, 0.6), growth 3-5 %/s, camera spin U(-5, 5) deg/s with a random walk;
//   - one light placed near where the true robot's kinematics puts the tip for random
//     pressures late in the run (so it is roughly reachable), 6-12 cm beyond it.
// Each run goes through every configuration given (fixed / online Jacobian x spin
// estimator). Prints a Markdown table per configuration: targets reached, closest approach,
// beta RMS error, and per run. Usage:
//   vine_adapt_sweep [--random N] [--seed S] [--configs fixed:eq50,online:bend_checked,...]
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "vine/experiments/spin_run.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/kinematics.hpp"

namespace {

using vine::servo::SpinEstimatorKind;
constexpr double kDeg = M_PI / 180.0;

struct Config {
  std::string name;
  bool online = false;
  SpinEstimatorKind spin = SpinEstimatorKind::kBendChecked;
};

struct Row {
  std::string scenario;
  int reached = 0, targets = 0;
  double closest_m = 0.0, beta_rms_deg = 0.0, beta_max_deg = 0.0;
  bool calibrated = false;
};

SpinEstimatorKind spinKind(const std::string& name) {
  if (name == "none") return SpinEstimatorKind::kNone;
  if (name == "eq50") return SpinEstimatorKind::kEq50;
  if (name == "model_aided") return SpinEstimatorKind::kModelAided;
  if (name == "bend_checked") return SpinEstimatorKind::kBendChecked;
  std::fprintf(stderr, "unknown spin estimator %s\n", name.c_str());
  std::exit(2);
}

std::vector<Config> parseConfigs(const std::string& list) {
  std::vector<Config> out;
  std::size_t start = 0;
  while (start < list.size()) {
    const std::size_t end = std::min(list.find(',', start), list.size());
    const std::string item = list.substr(start, end - start);
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos) {
      std::fprintf(stderr, "config %s: expected jacobian:spin\n", item.c_str());
      std::exit(2);
    }
    Config c;
    c.name = item;
    c.online = item.substr(0, colon) == "online";
    c.spin = spinKind(item.substr(colon + 1));
    out.push_back(c);
    start = end + 1;
  }
  return out;
}

vine::sim::Scenario randomized(const vine::sim::Scenario& base, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  vine::sim::Scenario s = base;
  s.name = "fig19_random_" + std::to_string(seed);
  s.seed = seed;
  vine::RobotParameters& t = s.truth;
  t.backbone.axial_stiffness_n_per_m *= uniform(0.8, 1.2);
  t.backbone.bending_stiffness_nm_per_rad *= uniform(0.8, 1.2);
  t.backbone.equilibrium_length_m *= uniform(0.98, 1.02);
  for (auto& spam : t.spams) {
    spam.angle_rad += uniform(-8, 8) * kDeg;
    spam.stiffness_per_kpa_n_per_m *= uniform(0.8, 1.2);
    spam.equilibrium_length_m *= uniform(0.98, 1.02);
  }
  s.growth.initial_alpha = uniform(0.3, 0.6);
  s.growth.rate_per_s = uniform(0.03, 0.05);
  s.spin.rate_deg_per_s = uniform(-5, 5);
  s.spin.random_walk_deg_per_sqrt_s = 0.5;
  const double t_late = 0.7 * s.duration_s;
  const double alpha = std::min(1.0, s.growth.initial_alpha + s.growth.rate_per_s * (t_late - s.growth.start_s));
  vine::Pressures p = vine::Pressures::Zero();
  const int lead = static_cast<int>(uniform(0, 3)) % 3;
  p[lead] = uniform(3, 7);
  p[(lead + 1) % 3] = uniform(0, 3);
  const vine::TipPose tip = vine::KinematicsModel(t).tipPose(alpha, p);
  const Eigen::Vector3d target = tip.p_BaseTip_Base + uniform(0.06, 0.12) * tip.R_BaseTip.col(2);
  s.targets.resize(1);
  s.targets[0].position_m = target;
  s.targets[0].light.position_m = target;
  return s;
}

Row runOne(const vine::sim::Scenario& scenario, const Config& config,
           const vine::nodes::LockstepOptions& base) {
  vine::nodes::LockstepOptions options = base;
  options.servo.online_jacobian.enabled = config.online;
  const vine::experiments::ClosedLoopSpinRun run =
      vine::experiments::runClosedLoopSpin(scenario, options, config.spin);
  Row row;
  row.scenario = scenario.name;
  row.calibrated = run.summary.calibration_ok;
  row.targets = static_cast<int>(run.summary.targets.size());
  for (const auto& t : run.summary.targets) {
    row.reached += t.reached ? 1 : 0;
    row.closest_m = std::max(row.closest_m, t.closest_approach_m);
  }
  row.beta_rms_deg = run.beta.rms_deg;
  row.beta_max_deg = run.beta.max_deg;
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  int random_runs = 6;
  std::uint64_t seed = 1;
  std::string configs = "fixed:model_aided,fixed:eq50,fixed:bend_checked,online:bend_checked";
  std::string scenarios = "fig19_grow_to_light,fig1_two_targets,fig17_step_15deg,fig20_obstacle_waypoint,target_lost_reacquired";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i], value = argv[i + 1];
    if (key == "--random") random_runs = std::stoi(value);
    else if (key == "--seed") seed = std::stoull(value);
    else if (key == "--configs") configs = value;
    else if (key == "--scenarios") scenarios = value;
    else {
      std::fprintf(stderr, "usage: vine_adapt_sweep [--random N] [--seed S] [--configs a:b,...] [--scenarios x,y]\n");
      return 2;
    }
  }
  const std::string dir = std::string(VINE_SOURCE_DIR) + "/config/scenarios/";
  std::vector<vine::sim::Scenario> runs;
  std::size_t start = 0;
  while (start < scenarios.size()) {
    const std::size_t end = std::min(scenarios.find(',', start), scenarios.size());
    if (end > start) runs.push_back(vine::sim::loadScenarioYaml(dir + scenarios.substr(start, end - start) + ".yaml"));
    start = end + 1;
  }
  const vine::sim::Scenario fig19 = vine::sim::loadScenarioYaml(dir + "fig19_grow_to_light.yaml");
  for (int k = 0; k < random_runs; ++k) runs.push_back(randomized(fig19, seed + k));

  vine::nodes::LockstepOptions base;
  base.servo = vine::io::loadServoYaml(std::string(VINE_SOURCE_DIR) + "/config/servo.yaml", fig19.robot);
  for (const Config& config : parseConfigs(configs)) {
    std::printf("\n### %s\n\n| run | calibrated | reached | worst closest approach [m] | beta RMS [deg] | beta max [deg] |\n|---|---|---|---|---|---|\n",
                config.name.c_str());
    int reached = 0, targets = 0;
    double rms_sum = 0.0;
    for (const vine::sim::Scenario& scenario : runs) {
      const Row row = runOne(scenario, config, base);
      reached += row.reached;
      targets += row.targets;
      rms_sum += row.beta_rms_deg;
      std::printf("| %s | %s | %d/%d | %.3f | %.2f | %.2f |\n", row.scenario.c_str(),
                  row.calibrated ? "yes" : "no", row.reached, row.targets, row.closest_m,
                  row.beta_rms_deg, row.beta_max_deg);
      std::fflush(stdout);
    }
    std::printf("| **all** | | %d/%d | | mean %.2f | |\n", reached, targets,
                rms_sum / static_cast<double>(runs.size()));
  }
  return 0;
}
