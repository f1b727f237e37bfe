#pragma once
// Random scenarios for `vine evaluate`: the closed loop on robots and scenes
// nobody tuned it for. Each scenario is drawn from (sweep seed, index) alone, so scenario 17
// of seed 1 is the same whatever the sweep's count, and is written as an ordinary scenario
// file that `vine demo --lockstep --scenario FILE` runs (docs/evaluate.md).
//
// What is drawn (uniformly unless said otherwise):
//   - the true robot around the controller's model: K, kappa and each k_i times
//     U(1 -+ 20 %), each psi_i + U(-+8 deg), l_eq and each l_i_eq times U(1 -+ 2 %); gravity,
//     tip mass, sPAM saturation and hysteresis on;
//   - the start length alpha_0 in [0.15, 0.7], the growth rate, a camera spin of
//     U(0, 10) deg/s with a random sign and a random walk;
//   - 1-3 targets (lights or markers) in sequence (each designated when the tip reaches the
//     one before), sometimes one hidden for an interval.
// Targets are reachable by the TRUE robot: target k is the true robot's tip at a drawn
// (alpha_k, p_k), solved with the simulator's own static shape (DiscreteBackbone: libvine's
// kinematics of the truth parameters plus gravity, tip mass and saturation), alpha_k growing
// along the sequence, p_k on at most two sPAMs up to a fraction of the pressure limit. Each
// is at least min_off_axis_deg (and at most max_off_axis_deg, in view) off the camera's axis
// where it is designated: the start pose (alpha_0, zero pressure, sagging under gravity) for
// the first target, the previous target's drawn pose for the others. Draws that fail these
// tests are redrawn (a bounded number of times); a sequence that cannot be continued ends
// early, so a scenario may hold fewer targets than drawn (GeneratedScenario says so).
#include <cstdint>
#include <string>
#include <vector>

#include "vine/sim/discrete_backbone.hpp"
#include "vine/sim/scenario.hpp"

namespace vine::experiments {

struct GeneratorOptions {
  double stiffness_spread = 0.20;          // K, kappa, k_i each times U(1 - s, 1 + s)
  double spam_angle_spread_deg = 8.0;      // psi_i each + U(-s, s)
  double length_spread = 0.02;             // l_eq, l_i_eq each times U(1 - s, 1 + s)
  double start_alpha_min = 0.15, start_alpha_max = 0.7;
  double growth_rate_min_per_s = 0.02, growth_rate_max_per_s = 0.05;
  double spin_rate_max_deg_per_s = 10.0;   // |rate| in [0, max], random sign
  double spin_random_walk_max_deg_per_sqrt_s = 1.0;
  int targets_min = 1, targets_max = 3;
  double light_probability = 0.5;          // each target a light, else a coloured marker
  double hidden_probability = 0.25;        // one target of the scenario hidden for a while
  double hidden_min_s = 0.5, hidden_max_s = 2.0;
  double min_off_axis_deg = 10.0;          // where the target is designated
  double max_off_axis_deg = 50.0;          // in view of the 170 deg camera, with a margin
  double view_margin = 0.8;                // and at most this x the camera's in-view half angle
  double max_pressure_fraction = 0.7;      // of limits.max_pressure_kpa, per sPAM
  double min_alpha_step = 0.08;            // growth from one target (or the start) to the next
  double min_target_distance_radii = 2.0;  // target from the designation tip, in reach radii
  double reach_radius_m = 0.05;
  double reach_radius_per_length = 0.0;    // at least this x the model's l_eq (0: reach_radius_m)
  double plane_clearance_m = 0.05;         // targets this far in front of every scene plane
  double growth_start_s = 1.0;
  double overgrow_alpha = 0.10;            // growth continues this far past the last target
  double settle_s = 4.0;                   // the run lasts this long after growth stops
  int max_draws_per_target = 300;

  /// Throws vine::InvalidInput naming the field.
  void validate() const;
};

/// A target as drawn: the true robot's configuration whose tip it is, and where it was
/// designated from.
struct DrawnTarget {
  double alpha = 0.0;
  Pressures pressures_kpa = Pressures::Zero();
  double off_axis_deg = 0.0;      // from the camera axis at the designation pose
  double distance_m = 0.0;        // from the tip at the designation pose
  Eigen::Vector3d p_DesignationTip_Base = Eigen::Vector3d::Zero();  // the tip there
  double expected_time_s = 0.0;   // scenario time at which growth reaches alpha
};

/// The drawn factors of the true robot (ratios and offsets to the controller's model).
struct DrawnRobot {
  double axial_stiffness_ratio = 1.0, bending_stiffness_ratio = 1.0, equilibrium_length_ratio = 1.0;
  std::array<double, kNumSpams> spam_stiffness_ratio{1.0, 1.0, 1.0};
  std::array<double, kNumSpams> spam_angle_offset_deg{0.0, 0.0, 0.0};
  std::array<double, kNumSpams> spam_length_ratio{1.0, 1.0, 1.0};
};

/// What a family drew, as classes of run (key, label): "robot_length" -> "0.6-1.2 m", ...
using FamilyClasses = std::vector<std::pair<std::string, std::string>>;

struct GeneratedScenario {
  std::uint64_t sweep_seed = 0;
  int index = 0;
  sim::Scenario scenario;           // ready to run; scenario.truth is the drawn robot
  DrawnRobot robot;
  int targets_drawn = 0;            // before a sequence that could not be continued ended
  std::vector<DrawnTarget> targets;  // as scenario.targets
  int hidden_target = -1;           // the target with a hidden interval (-1: none)
  FamilyClasses classes;            // the family's draws (empty for a family without blocks)
  bool drew_model_robot = false;    // scenario.robot and .physics are drawn (files of their own)
  bool drew_camera = false;         // scenario.camera is drawn (a file of its own)
  bool drew_room = false;           // noise, lighting and base pose are drawn
  bool drew_clutter = false;        // scene lights, markers, boxes, tunnels are drawn
};

struct ScenarioFamily;

/// Draws scenario `index` of `sweep_seed` around `base` (its robot is the controller's model;
/// its physics, camera, base pose, scene planes, noise and main-tube pressure are kept; its
/// boxes, tunnels, scene lights and markers, targets, open loop and initial pressures are
/// dropped, so nothing hides or imitates a target). Throws vine::InvalidInput if no first
/// target can be placed (options too tight for the robot).
GeneratedScenario generateScenario(const sim::Scenario& base, const GeneratorOptions& options,
                                   std::uint64_t sweep_seed, int index);

/// The same, drawn from a family (scenario_family.hpp): its optional blocks draw the model
/// robot, camera, room and clutter first (the clutter after the targets) on a stream of their
/// own; the generator's draws follow as above around the drawn model.
GeneratedScenario generateScenario(const sim::Scenario& base, const ScenarioFamily& family, std::uint64_t sweep_seed,
                                   int index);

/// The true robot's static shape as the simulator solves it (gravity and tip mass as
/// scenario.effects say, saturation too), for drawing and checking targets.
class TrueRobotShape {
 public:
  explicit TrueRobotShape(const sim::Scenario& scenario);
  TipPose tipPose(double alpha, const Pressures& pressures_kpa);
  /// The body's nodes (base frame) of the last tipPose.
  const std::vector<Eigen::Vector3d>& bodyNodes() const { return backbone_.p_BaseNode_Base(); }

 private:
  sim::DiscreteBackbone backbone_;
  sim::BackboneLoad load_;
};

/// Angle [deg] between the camera axis of `pose` (tip z) and the bearing to p_Base.
double offAxisDeg(const TipPose& pose, const Eigen::Vector3d& p_Base);

/// Where the target after `p_Reached_Base` is designated: the moment the tip enters the
/// reach sphere of the target just reached, having come at it straight from where that one
/// was designated (`p_DesignatedFrom_Base`), its camera axis on it. The servo centres its
/// target and eversion grows the tip along its axis; the true robot's pose at the target
/// itself is never where a switch happens (with a 5.5 cm reach radius at 13 cm, wide run
/// 0035's next target was 48 deg off that pose's axis and outside the view at the switch).
/// Only the axis and the tip of the pose are meaningful.
TipPose designationPoseAfter(const Eigen::Vector3d& p_DesignatedFrom_Base, const Eigen::Vector3d& p_Reached_Base,
                             double reach_radius_m);

/// The scenario file text (and the true robot's, written next to it as `truth_file`), in
/// the format of config/scenarios/*.yaml. `base_yaml_text` is the base scenario's file, whose
/// base_pose, scene (planes and lighting), noise and imu_mount_rpy_deg blocks are copied;
/// robot_file, physics_file and camera_file are the names the scenario refers to (relative
/// to its folder).
struct ScenarioFileNames {
  std::string robot_file, truth_file, physics_file, camera_file;
};
std::string generatedScenarioYaml(const GeneratedScenario& generated, const std::string& base_yaml_text,
                                  const ScenarioFileNames& files);

}  // namespace vine::experiments
