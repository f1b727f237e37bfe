// The paper's closed-loop experiments on the whole system in lockstep (every node over the
// in-memory bus, simulated clock; the servo calibrates its Jacobian at start-up first), with
// the repository's servo configuration. One test per scenario, each its own ctest entry.
//   Fig. 1  two targets: reaches both, in order.
//   Fig. 17 a 15 degree step: the servo's angular error settles below 5 % of the step within
//           2 s of the switch to the new target, and the true bearing agrees.
//   Fig. 18 into a tunnel, then to the light beyond it: reaches the mouth, then points at the
//           light (0.8 m out, beyond the robot's reach).
//   Fig. 19 grows to a light 18 degrees off its axis while keeping it centred: reaches it.
//   Fig. 20 around an obstacle by a waypoint: reaches the waypoint, then the light, and no
//           part of the backbone ever touches the obstacle.
// Every run also checks that no accepted set-point exceeded the pressure limit and that no
// message was dropped.
//
// The tracker follows designations and picks its kind by the designated target (the
// lockstep system's kind_per_target): the dot tracker on lights, the template tracker on
// coloured markers. Figs. 1 and 18 start short: their calibration strokes refused at the old
// initial lengths because the first marker sat about half the robot's length beyond the tip,
// where a bend's camera rotation and tip shift cancel in the image (see their YAML). Fig. 20's
// old scene was unreachable without the tube going through the box (sampling the true
// robot's kinematics: every configuration bringing the tip within 5 cm of the light had its
// backbone through it, best clearance -0.024 m); its new scene (see its YAML) keeps the box
// across the straight path, and the Fig20Geometry test below checks it on the kinematics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>

#include "vine/bus/typed_channel.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/kinematics.hpp"
#include "vine/nodes/lockstep_system.hpp"

namespace vine::nodes {
namespace {

struct StatusSample {
  double t_s;  // since the start-up calibration ended (the scenario's clock)
  int state;
  int target_id;
  double angular_error_deg;
  double true_off_axis_deg;  // the designated target's, from the simulator
  int true_target;
};

struct ScenarioRun {
  sim::Scenario scenario;
  RunSummary summary;
  std::vector<StatusSample> samples;
  double min_obstacle_clearance_m = std::numeric_limits<double>::infinity();
  // Contact (scenarios with contact.enabled): deepest sample, ticks with a sample touching,
  // and how far the middle of the body moved sideways (base x, y) while touching.
  double max_penetration_m = 0.0;
  std::int64_t ticks = 0, touching_ticks = 0;
  double mid_body_sideways_m = 0.0;
};

// Distance from p (World) to an oriented box.
double distanceToBox(const sim::BoxSpec& box, const Eigen::Vector3d& p_World) {
  const Eigen::Vector3d local = box.R_WorldBox.transpose() * (p_World - box.center_world_m);
  const Eigen::Vector3d outside = (local.cwiseAbs() - box.half_size_m).cwiseMax(0.0);
  return outside.norm();
}

// Clearance between the tube's surface (the backbone polyline p_Base, sampled between nodes)
// and every box of the scene; negative when they overlap.
double obstacleClearance(const sim::Scenario& scenario, const std::vector<Eigen::Vector3d>& nodes) {
  const double radius_m = 0.5 * scenario.truth.backbone.diameter_m;
  const sim::BasePose& base = scenario.base_pose;
  double clearance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector3d p_Base = nodes[k] + (nodes[k + 1] - nodes[k]) * (j / 4.0);
      const Eigen::Vector3d p_World = base.p_WorldBase_World + base.R_WorldBase * p_Base;
      for (const sim::BoxSpec& box : scenario.scene.boxes) {
        clearance = std::min(clearance, distanceToBox(box, p_World) - radius_m);
      }
    }
  }
  return clearance;
}

ScenarioRun runScenario(const std::string& name, const bus::LossOptions& loss = {}, std::int64_t feature_delay_us = -1) {
  ScenarioRun run;
  run.scenario = sim::loadScenarioYaml(VINE_SOURCE_DIR "/config/scenarios/" + name + ".yaml");
  LockstepOptions options;
  options.servo = io::loadServoYaml(VINE_SOURCE_DIR "/config/servo.yaml", run.scenario.robot);
  options.record = false;
  options.loss = loss;
  options.feature_delay_us = feature_delay_us;  // -1: servo.yaml's gains.loop_delay_s
  LockstepSystem system(run.scenario, options);
  std::optional<std::int64_t> scenario_start_us;
  bus::Subscription<vine_lcm::jacobian_calibration_t> calibrated(
      system.bus(), bus::channels::kJacobianCalibration,
      [&](const vine_lcm::jacobian_calibration_t& c) { scenario_start_us = c.utime; });
  std::optional<vine_lcm::sim_truth_t> truth;
  bus::Subscription<vine_lcm::sim_truth_t> truths(system.bus(), bus::channels::kSimTruth,
                                                   [&](const vine_lcm::sim_truth_t& t) { truth = t; });
  bus::Subscription<vine_lcm::servo_status_t> statuses(
      system.bus(), bus::channels::kServoStatus, [&](const vine_lcm::servo_status_t& s) {
        if (!scenario_start_us || !truth) return;
        run.samples.push_back({(s.utime - *scenario_start_us) * 1e-6, s.state, s.target_id, s.angular_error_deg,
                               truth->target_off_axis_deg, truth->target_index});
      });
  std::int64_t ticks = 0;
  std::optional<Eigen::Vector2d> mid_body_first_touch;
  run.summary = system.run([&](std::int64_t) {
    const sim::GroundTruth& truth_now = system.simulator().groundTruth();
    ++run.ticks;
    if (!truth_now.contacts.empty()) {
      ++run.touching_ticks;
      for (const sim::ContactPoint& c : truth_now.contacts) run.max_penetration_m = std::max(run.max_penetration_m, c.penetration_m);
      const Eigen::Vector2d mid = truth_now.p_BaseNode_Base[truth_now.p_BaseNode_Base.size() / 2].head<2>();
      if (!mid_body_first_touch) mid_body_first_touch = mid;
      run.mid_body_sideways_m = std::max(run.mid_body_sideways_m, (mid - *mid_body_first_touch).norm());
    }
    if (++ticks % 33 == 0 && !run.scenario.scene.boxes.empty()) {
      run.min_obstacle_clearance_m =
          std::min(run.min_obstacle_clearance_m, obstacleClearance(run.scenario, system.simulator().groundTruth().p_BaseNode_Base));
    }
  });
  std::cout << name << ": calibration " << run.summary.calibration_s << " s, wall " << run.summary.wall_s << " s\n";
  if (run.scenario.contact.enabled) {
    std::cout << "  contact: touching " << 100.0 * run.touching_ticks / std::max<std::int64_t>(run.ticks, 1)
              << " % of ticks, deepest " << run.max_penetration_m * 1e3 << " mm, mid-body moved sideways "
              << run.mid_body_sideways_m * 1e3 << " mm while touching\n";
  }
  for (const TargetOutcome& t : run.summary.targets) {
    std::cout << "  " << t.name << ": reached " << t.reached << " at " << t.time_s << " s, closest "
              << t.closest_approach_m << " m\n";
  }
  EXPECT_TRUE(run.summary.calibration_ok) << run.summary.calibration_failure;
  EXPECT_LE(run.summary.max_pressure_kpa, run.scenario.robot.limits.max_pressure_kpa);
  for (const auto& [channel, drops] : run.summary.drops_per_channel) EXPECT_EQ(drops, 0) << channel;
  return run;
}

void expectReachedInOrder(const RunSummary& summary, std::size_t targets) {
  ASSERT_EQ(summary.targets.size(), targets);
  for (std::size_t i = 0; i < summary.targets.size(); ++i) {
    EXPECT_TRUE(summary.targets[i].reached) << summary.targets[i].name;
    if (i > 0) {
      EXPECT_GT(summary.targets[i].time_s, summary.targets[i - 1].time_s) << summary.targets[i].name;
    }
  }
}

TEST(LockstepScenario, Fig1ReachesBothTargetsInOrder) {
  expectReachedInOrder(runScenario("fig1_two_targets").summary, 2);
}

TEST(LockstepScenario, Fig17StepSettlesBelowFivePercentWithinTwoSeconds) {
  const ScenarioRun run = runScenario("fig17_step_15deg");
  // The step: the first status on light B (target 1), once the servo has switched to it.
  const auto step = std::find_if(run.samples.begin(), run.samples.end(), [](const StatusSample& s) {
    return s.target_id == 1 && s.state == vine_lcm::servo_status_t::STATE_SERVOING;
  });
  ASSERT_NE(step, run.samples.end()) << "the servo never switched to light B";
  const auto first_error = std::find_if(step, run.samples.end(), [](const StatusSample& s) { return s.angular_error_deg > 5.0; });
  ASSERT_NE(first_error, run.samples.end());
  const double initial_deg = first_error->angular_error_deg;
  EXPECT_NEAR(initial_deg, 15.0, 1.5);  // B is 15 degrees off the axis aligned on A
  double settled_at_s = step->t_s;
  for (auto it = step; it != run.samples.end(); ++it) {
    if (it->angular_error_deg >= 0.05 * initial_deg || it->state == vine_lcm::servo_status_t::STATE_TARGET_LOST) {
      settled_at_s = it->t_s;
    }
  }
  const double settle_s = settled_at_s - step->t_s;
  std::cout << "fig17: step at " << step->t_s << " s, initial " << initial_deg << " deg, settled below 5 % after "
            << settle_s << " s; final true off-axis " << run.samples.back().true_off_axis_deg << " deg\n";
  EXPECT_LT(settle_s, 2.0);
  EXPECT_LT(run.samples.back().angular_error_deg, 0.05 * initial_deg);  // and stays settled to the end
  EXPECT_EQ(run.samples.back().true_target, 1);
  EXPECT_LT(run.samples.back().true_off_axis_deg, 0.05 * 15.0);  // the truth agrees: it is light B
}

// The light is 0.80 m out, beyond the tunnel and beyond the 0.42 m robot's reach: after the
// mouth, the robot must point at it (true bearing), not touch it.
TEST(LockstepScenario, Fig18ReachesTheTunnelMouthThenPointsAtTheLight) {
  const ScenarioRun run = runScenario("fig18_tunnel_to_light");
  ASSERT_EQ(run.summary.targets.size(), 2u);
  EXPECT_TRUE(run.summary.targets[0].reached);
  ASSERT_FALSE(run.samples.empty());
  std::cout << "fig18: final true off-axis " << run.samples.back().true_off_axis_deg << " deg\n";
  EXPECT_EQ(run.samples.back().true_target, 1);
  EXPECT_EQ(run.samples.back().target_id, 1);
  EXPECT_LT(run.samples.back().true_off_axis_deg, 2.0);
}

TEST(LockstepScenario, Fig19GrowsToTheLight) {
  const ScenarioRun run = runScenario("fig19_grow_to_light");
  expectReachedInOrder(run.summary, 1);
  EXPECT_LT(run.summary.targets[0].closest_approach_m, 0.05);
}

// A bus as bad as UDP under load: 20 % of the messages on every channel lost (a seeded stream
// per channel) and 10 % of the rest delayed by up to 20 ms (out of order). The light is still
// reached (`vine demo --lockstep --loss 0.2 --delay-fraction 0.1`, loss seeds 1-10: 10 of 10,
// closest 0.06-0.36 cm). Before the servo repeated its growth words, seed 7 lost the release
// after calibration and never grew (closest 0.22 m).
TEST(LockstepScenario, Fig19ReachesTheLightWithTwentyPercentLossOnEveryChannel) {
  bus::LossOptions loss;
  loss.drop_fraction = 0.2;
  loss.delay_fraction = 0.1;
  loss.max_delay_ms = 20.0;
  loss.seed = 1;
  const ScenarioRun run = runScenario("fig19_grow_to_light", loss);
  expectReachedInOrder(run.summary, 1);
  EXPECT_LT(run.summary.targets[0].closest_approach_m, 0.05);
  for (const char* channel : {bus::channels::kCamera, bus::channels::kPressureCommand, bus::channels::kSensorPressures,
                              bus::channels::kValveOutput, bus::channels::kFeature}) {
    const bus::ChannelLoss& c = run.summary.bus_loss_per_channel.at(channel);
    EXPECT_NEAR(static_cast<double>(c.dropped) / static_cast<double>(c.published), 0.2, 0.03) << channel;
    EXPECT_GT(c.delayed, 0) << channel;
  }
}

// On a loaded machine the processes answer frames a median 21 ms and a p99 of
// 160-280 ms after exposure (docs/system.md, Latency). With 50 ms of delay the former gains
// (Kp* 8, Kd* 2: Kd = 1, gain margin 1.76 there) missed the light by 10.6 cm; the new ones
// (gain margin 7.2, docs/servo.md) reach it.
TEST(LockstepScenario, Fig19GrowsToTheLightWithA50msLoopDelay) {
  const ScenarioRun run = runScenario("fig19_grow_to_light", {}, 50'000);
  expectReachedInOrder(run.summary, 1);
  EXPECT_LT(run.summary.targets[0].closest_approach_m, 0.05);
}

TEST(LockstepScenario, Fig20PassesTheObstacleByTheWaypoint) {
  const ScenarioRun run = runScenario("fig20_obstacle_waypoint");
  ASSERT_FALSE(run.scenario.scene.boxes.empty());
  expectReachedInOrder(run.summary, 2);
  std::cout << "fig20: least clearance to the obstacle " << run.min_obstacle_clearance_m << " m\n";
  EXPECT_GT(run.min_obstacle_clearance_m, 0.0);
}

// The scene's geometry, on the true robot's constant-curvature kinematics (no gravity sag)
// sampled over the joint limits: for each target, the best clearance to the obstacle among
// the configurations that bring the tip within its reach radius (-inf: none reaches it).
struct Reachability {
  std::vector<double> best_clearance_m;
  double straight_clearance_m = 0.0;  // the straight robot at full length
  int tip_mismatches = 0;             // arcs whose end is not the model's tip (must be none)
};

std::vector<Eigen::Vector3d> arcNodes(const KinematicsModel& model, double alpha, const Pressures& p) {
  const ArcParameters arc = model.arcParameters(alpha, p);
  const Eigen::Vector3d d_Base(std::cos(arc.phi_rad), std::sin(arc.phi_rad), 0.0);
  std::vector<Eigen::Vector3d> nodes;
  for (int k = 0; k <= 20; ++k) {
    const double s_m = arc.length_m * k / 20.0;
    const double bend = arc.theta_rad * k / 20.0;
    nodes.push_back(arc.theta_rad < 1e-9 ? Eigen::Vector3d(0.0, 0.0, s_m)
                                         : (arc.length_m / arc.theta_rad) *
                                               ((1.0 - std::cos(bend)) * d_Base + std::sin(bend) * Eigen::Vector3d::UnitZ()));
  }
  return nodes;
}

Reachability sampleReachability(const sim::Scenario& scenario) {
  const KinematicsModel model(scenario.truth);
  const RobotLimits& limits = scenario.truth.limits;
  Reachability r;
  r.best_clearance_m.assign(scenario.targets.size(), -std::numeric_limits<double>::infinity());
  const int levels = 12;
  for (double alpha = limits.alpha_min; alpha <= limits.alpha_max + 1e-9; alpha += 0.02) {
    for (int i = 0; i < levels * levels * levels; ++i) {
      const Pressures p = limits.max_pressure_kpa / (levels - 1) *
                          Eigen::Vector3d(i % levels, (i / levels) % levels, i / (levels * levels));
      const std::vector<Eigen::Vector3d> nodes = arcNodes(model, alpha, p);
      if ((nodes.back() - model.tipPose(alpha, p).p_BaseTip_Base).norm() > 1e-6) ++r.tip_mismatches;
      const double clearance = obstacleClearance(scenario, nodes);
      for (std::size_t t = 0; t < scenario.targets.size(); ++t) {
        if ((nodes.back() - scenario.targets[t].position_m).norm() < scenario.targets[t].reach_radius_m) {
          r.best_clearance_m[t] = std::max(r.best_clearance_m[t], clearance);
        }
      }
    }
  }
  r.straight_clearance_m = obstacleClearance(scenario, arcNodes(model, limits.alpha_max, Pressures::Zero()));
  return r;
}

// Fig. 20's scene is a real detour: growing straight runs into the box, yet both the
// waypoint and the light can be reached with the tube clear of it.
TEST(Fig20Geometry, TheBoxBlocksTheStraightPathButTheWaypointAndTheLightAreReachableClearOfIt) {
  const sim::Scenario scenario = sim::loadScenarioYaml(VINE_SOURCE_DIR "/config/scenarios/fig20_obstacle_waypoint.yaml");
  const Reachability r = sampleReachability(scenario);
  std::cout << "fig20 geometry: straight clearance " << r.straight_clearance_m << " m; best clearance reaching";
  for (std::size_t t = 0; t < r.best_clearance_m.size(); ++t) std::cout << " " << scenario.targets[t].name << " " << r.best_clearance_m[t] << " m";
  std::cout << "\n";
  EXPECT_EQ(r.tip_mismatches, 0);
  EXPECT_LT(r.straight_clearance_m, 0.0);
  ASSERT_EQ(r.best_clearance_m.size(), 2u);
  EXPECT_GT(r.best_clearance_m[0], 0.01);
  EXPECT_GT(r.best_clearance_m[1], 0.01);
}

// ---- the paper's runs with contact (sim/contact.hpp) ----------------------------

constexpr double kContactPenetrationToleranceM = 5e-4;  // as tests/sim/contact_test.cpp

// Fig. 18 as the paper ran it: steered into the tunnel (its entrance designated: a point of
// the scene, followed by its appearance), the light designated once inside, grown through the
// tunnel with the body bearing on its wall, and on to the light beyond the exit. (Seeds 1-5
// and 18: both targets reached, the light at 23.07 s, closest 1.77-1.86 cm; docs/simulator.md.
// With the former marker ball on the tunnel's axis the tip grew into the ball, which covered
// the light; and the template tracker lost the ball as it swelled in the image.)
TEST(LockstepContactScenario, Fig18GrowsThroughTheTunnelConstrainedThenReachesTheLight) {
  const ScenarioRun run = runScenario("fig18_tunnel_contact");
  expectReachedInOrder(run.summary, 2);
  EXPECT_GT(run.touching_ticks, 0);
  EXPECT_LT(run.max_penetration_m, kContactPenetrationToleranceM);
}

// Fig. 20 with the box right across the straight path and the light behind it: by the
// waypoint, then the light, the tube bearing on the box (no contact-free path exists: the
// geometry test below).
TEST(LockstepContactScenario, Fig20PassesTheObstacleByTheWaypointBearingOnIt) {
  const ScenarioRun run = runScenario("fig20_obstacle_contact");
  expectReachedInOrder(run.summary, 2);
  EXPECT_GT(run.touching_ticks, 0);
  EXPECT_LT(run.max_penetration_m, kContactPenetrationToleranceM);
}

// On the true robot's constant-curvature kinematics, sampled as for Fig20Geometry above.
TEST(Fig20ContactGeometry, NoConstantCurvatureBodyReachesTheLightClearOfTheBox) {
  const sim::Scenario scenario = sim::loadScenarioYaml(VINE_SOURCE_DIR "/config/scenarios/fig20_obstacle_contact.yaml");
  const Reachability r = sampleReachability(scenario);
  std::cout << "fig20 contact geometry: straight clearance " << r.straight_clearance_m << " m; best clearance reaching";
  for (std::size_t t = 0; t < r.best_clearance_m.size(); ++t) std::cout << " " << scenario.targets[t].name << " " << r.best_clearance_m[t] << " m";
  std::cout << "\n";
  EXPECT_LT(r.straight_clearance_m, 0.0);
  ASSERT_EQ(r.best_clearance_m.size(), 2u);
  // The light cannot be reached clear of the box: the body must bear on it. (Nor, by 2.6 mm,
  // can the waypoint: the tube grazes the box's corner on the way, printed above.)
  EXPECT_LT(r.best_clearance_m[1], 0.0);
}

// Sec. VI: the tube grows onto a table (beyond the length it calibrated at, in free space) and
// rests on it while the servo steers the tip to the light; the whole body moves (slides on
// the table) when it bends.
TEST(LockstepContactScenario, GrowingOntoATableTheTipIsSteeredToTheLight) {
  const ScenarioRun run = runScenario("growing_onto_table_to_light");
  expectReachedInOrder(run.summary, 1);
  std::cout << "growing onto a table: touching " << run.touching_ticks << " of " << run.ticks << " ticks, mid-body moved "
            << run.mid_body_sideways_m << " m sideways, deepest " << run.max_penetration_m << " m\n";
  EXPECT_GT(run.touching_ticks, 2000);  // resting for more than 2 s of the 1 kHz ticks (seed 19: 6.5 s)
  EXPECT_GT(run.mid_body_sideways_m, 0.01);
  EXPECT_LT(run.max_penetration_m, kContactPenetrationToleranceM);
}

// The same with the table under the whole body from the start. DISABLED: the start-up
// calibration refuses it (seeds 19, 1, 2): sPAM 1 (at 90 deg, base y = down) bends the body
// into the table, so its column is 16 % of the strongest (calibration.min_column_ratio 25 %) at
// its largest stroke (the bend limit); with the ratio lowered to 10 % its repeated strokes
// differ by 140 % of its response (stick-slip on the table). The weak column is physics, not a
// dead sPAM, but the calibration cannot tell them apart from the image. Calibrate in free space
// (the test above), or a calibration that models a one-sided constraint.
TEST(LockstepContactScenario, DISABLED_RestingOnATableTheTipIsSteeredToTheLight) {
  const ScenarioRun run = runScenario("resting_on_table_to_light");
  expectReachedInOrder(run.summary, 1);
  EXPECT_GT(run.touching_ticks, run.ticks / 2);
  EXPECT_GT(run.mid_body_sideways_m, 0.01);
  EXPECT_LT(run.max_penetration_m, kContactPenetrationToleranceM);
}

}  // namespace
}  // namespace vine::nodes
