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
// DISABLED until the tracker follows designations (the trackers work): Figs. 1, 17, 18 and 20
// need the tracker to stamp its features with the designated target's id and to acquire that
// target (the simulator's operator designates it at its pixel), and Figs. 1, 18 and 20 need
// a tracker for coloured markers. Today's vpDot2 node always reports target 0 and the
// brightest blob, so: Fig. 17 switches to light B and finds it "lost". (With a tracker that
// takes the designation's id and the bright region nearest its pixel, Fig. 17 steps 14.9 deg
// and settles below 5 % in 1.5 s; it took 2.1 s, with a 1 deg plateau, until the valve PI
// stopped fighting the rise with the integral a fast fall had wound up:
// ValveController.AnIntegralWoundUpByAFastFallDoesNotFightTheRise.) Figs. 1, 18, 20 never calibrate (no bright blob, or
// only the light behind the obstacle) and Fig. 20 grows straight through the box (clearance
// -0.024 m, the check works). Remove the DISABLED_ prefixes once the tracker does both:
// merged with the trackers branch (designations followed), Fig. 17 passes (1.53 s). With the
// template tracker (not yet the lockstep default) Fig. 20 reaches the waypoint at 6.8 s and
// Fig. 1 calibrates but reaches neither target; Fig. 18 with KLT refuses calibration.
// Fig. 20 then still needs new geometry: sampling the true robot's kinematics (60000
// configurations within the limits), every one that brings the tip within 5 cm of the light
// has its backbone through the box (best clearance -0.024 m): a constant-curvature body cannot
// reach behind a wall that spans its bending plane without contact, which is not simulated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "vine/bus/typed_channel.hpp"
#include "vine/io/scenario_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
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
};

// Distance from p (World) to an oriented box.
double distanceToBox(const sim::BoxSpec& box, const Eigen::Vector3d& p_World) {
  const Eigen::Vector3d local = box.R_WorldBox.transpose() * (p_World - box.center_world_m);
  const Eigen::Vector3d outside = (local.cwiseAbs() - box.half_size_m).cwiseMax(0.0);
  return outside.norm();
}

// Clearance between the tube's surface (backbone polyline, sampled between nodes) and every
// box of the scene; negative when they overlap.
double obstacleClearance(const sim::Scenario& scenario, const sim::GroundTruth& truth) {
  const double radius_m = 0.5 * scenario.truth.backbone.diameter_m;
  const sim::BasePose& base = scenario.base_pose;
  double clearance = std::numeric_limits<double>::infinity();
  const std::vector<Eigen::Vector3d>& nodes = truth.p_BaseNode_Base;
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

ScenarioRun runScenario(const std::string& name) {
  ScenarioRun run;
  run.scenario = io::loadScenarioYaml(VINE_SOURCE_DIR "/config/scenarios/" + name + ".yaml");
  LockstepOptions options;
  options.servo = io::loadServoYaml(VINE_SOURCE_DIR "/config/servo.yaml", run.scenario.robot);
  options.record = false;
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
  run.summary = system.run([&](std::int64_t) {
    if (++ticks % 33 == 0 && !run.scenario.scene.boxes.empty()) {
      run.min_obstacle_clearance_m =
          std::min(run.min_obstacle_clearance_m, obstacleClearance(run.scenario, system.simulator().groundTruth()));
    }
  });
  std::cout << name << ": calibration " << run.summary.calibration_s << " s, wall " << run.summary.wall_s << " s\n";
  for (const TargetOutcome& t : run.summary.targets) {
    std::cout << "  " << t.name << ": reached " << t.reached << " at " << t.time_s << " s, closest "
              << t.closest_approach_m << " m\n";
  }
  EXPECT_TRUE(run.summary.calibration_ok);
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

TEST(LockstepScenario, DISABLED_Fig1ReachesBothTargetsInOrder) {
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
TEST(LockstepScenario, DISABLED_Fig18ReachesTheTunnelMouthThenPointsAtTheLight) {
  const ScenarioRun run = runScenario("fig18_tunnel_to_light");
  ASSERT_EQ(run.summary.targets.size(), 2u);
  EXPECT_TRUE(run.summary.targets[0].reached);
  ASSERT_FALSE(run.samples.empty());
  EXPECT_EQ(run.samples.back().true_target, 1);
  EXPECT_EQ(run.samples.back().target_id, 1);
  EXPECT_LT(run.samples.back().true_off_axis_deg, 2.0);
}

TEST(LockstepScenario, Fig19GrowsToTheLight) {
  const ScenarioRun run = runScenario("fig19_grow_to_light");
  expectReachedInOrder(run.summary, 1);
  EXPECT_LT(run.summary.targets[0].closest_approach_m, 0.05);
}

TEST(LockstepScenario, DISABLED_Fig20PassesTheObstacleByTheWaypoint) {
  const ScenarioRun run = runScenario("fig20_obstacle_waypoint");
  ASSERT_FALSE(run.scenario.scene.boxes.empty());
  expectReachedInOrder(run.summary, 2);
  std::cout << "fig20: least clearance to the obstacle " << run.min_obstacle_clearance_m << " m\n";
  EXPECT_GT(run.min_obstacle_clearance_m, 0.0);
}

}  // namespace
}  // namespace vine::nodes
