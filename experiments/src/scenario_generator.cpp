#include "vine/experiments/scenario_generator.hpp"
#include "vine/experiments/scenario_family.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/number_text.hpp"
#include "vine/sim/backbone_load.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "family_draws.hpp"
#include "scenario_draw.hpp"

namespace vine::experiments {
namespace {

void require(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) throw InvalidInput("generator." + field + ": " + problem);
}

void requireRange(double lo, double hi, const std::string& field) {
  require(std::isfinite(lo) && std::isfinite(hi) && lo >= 0.0 && lo <= hi, field, "must be a finite range 0 <= min <= max");
}

DrawnRobot drawRobot(Draw& draw, const GeneratorOptions& o, const RobotParameters& model, RobotParameters& truth) {
  DrawnRobot d;
  truth = model;
  d.axial_stiffness_ratio = draw.spread(o.stiffness_spread);
  d.bending_stiffness_ratio = draw.spread(o.stiffness_spread);
  d.equilibrium_length_ratio = draw.spread(o.length_spread);
  truth.backbone.axial_stiffness_n_per_m *= d.axial_stiffness_ratio;
  truth.backbone.bending_stiffness_nm_per_rad *= d.bending_stiffness_ratio;
  truth.backbone.equilibrium_length_m *= d.equilibrium_length_ratio;
  for (int i = 0; i < kNumSpams; ++i) {
    d.spam_stiffness_ratio[i] = draw.spread(o.stiffness_spread);
    d.spam_angle_offset_deg[i] = draw.uniform(-o.spam_angle_spread_deg, o.spam_angle_spread_deg);
    d.spam_length_ratio[i] = draw.spread(o.length_spread);
    SpamParameters& s = truth.spams[i];
    s.stiffness_per_kpa_n_per_m *= d.spam_stiffness_ratio[i];
    s.angle_rad += d.spam_angle_offset_deg[i] * kRadPerDeg;
    s.equilibrium_length_m *= d.spam_length_ratio[i];
  }
  truth.validate();  // l_i_eq < l_eq holds for any model with more than 4 % of contraction
  return d;
}

/// Signed distance of p_World in front of the plane (along its normal).
double inFrontOf(const sim::PlaneSpec& plane, const Eigen::Vector3d& p_World) {
  return (p_World - plane.point_world_m).dot(plane.normal_world.normalized());
}

bool clearOfPlanes(const sim::Scenario& s, const Eigen::Vector3d& p_Base, double clearance_m) {
  const Eigen::Vector3d p_World = s.base_pose.p_WorldBase_World + s.base_pose.R_WorldBase * p_Base;
  return std::all_of(s.scene.planes.begin(), s.scene.planes.end(),
                     [&](const sim::PlaneSpec& plane) { return inFrontOf(plane, p_World) >= clearance_m; });
}

/// A pressure direction on at most two sPAMs (a least-pressure set-point never co-contracts
/// all three), its largest component 1.
Pressures drawPressureDirection(Draw& draw) {
  Pressures d = Pressures::Zero();
  const int first = draw.integer(0, kNumSpams - 1);
  const int second = (first + draw.integer(1, kNumSpams - 1)) % kNumSpams;
  d[first] = 1.0;
  d[second] = draw.uniform(0.0, 1.0);
  return d;
}

/// The pressure scale s in [0, max_kpa] along `direction` at which the tip at `alpha` is
/// `goal_deg` off the camera axis of `from` (bisection; the angle grows with the bend), or
/// -1 if the bend at max_kpa does not get there.
double pressureScaleFor(TrueRobotShape& shape, const TipPose& from, double alpha, const Pressures& direction,
                        double max_kpa, double goal_deg) {
  auto off = [&](double scale) { return offAxisDeg(from, shape.tipPose(alpha, scale * direction).p_BaseTip_Base); };
  double lo = 0.0, hi = max_kpa;
  if (off(hi) < goal_deg || off(lo) > goal_deg) return -1.0;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (off(mid) < goal_deg ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The target just reached, which the camera at the next designation pose looks at from its
/// reach radius: a marker there fills much of the view, and what lies behind it cannot be
/// clicked on.
struct ReachedTarget {
  Eigen::Vector3d p_Base = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

// Beyond the reached target's angular radius: the tip stops anywhere on the reach sphere, not
// exactly on the approach line the designation pose assumes.
constexpr double kSightMarginDeg = 5.0;

/// Whether p_Base is seen beside the reached target from `from` (true without one).
bool clearOfReached(const TipPose& from, const Eigen::Vector3d& p_Base, const std::optional<ReachedTarget>& reached) {
  if (!reached) return true;
  const Eigen::Vector3d to_reached = reached->p_Base - from.p_BaseTip_Base;
  const Eigen::Vector3d to_target = p_Base - from.p_BaseTip_Base;
  const double distance_m = to_reached.norm();
  const double angular_radius_deg = std::asin(std::min(1.0, reached->radius_m / distance_m)) / kRadPerDeg;
  const double cosine = std::clamp(to_reached.dot(to_target) / (distance_m * to_target.norm()), -1.0, 1.0);
  return std::acos(cosine) / kRadPerDeg >= angular_radius_deg + kSightMarginDeg;
}

/// One target drawn from the designation pose `from` with alpha in (previous_alpha, alpha_hi]:
/// the angle off the axis drawn uniformly, the pressures found that give it; false if the
/// draw fails a test (the caller draws again): off the axis as drawn, far enough, clear of the
/// planes and not behind the target reached before it.
bool drawTarget(Draw& draw, const GeneratorOptions& o, const sim::Scenario& s, TrueRobotShape& shape,
                const TipPose& from, const std::optional<ReachedTarget>& reached, double previous_alpha,
                double alpha_hi, DrawnTarget& t, TipPose& at) {
  const double max_kpa = o.max_pressure_fraction * s.truth.limits.max_pressure_kpa;
  t.alpha = draw.uniform(previous_alpha + o.min_alpha_step, alpha_hi);
  const double goal_deg = draw.uniform(o.min_off_axis_deg, o.max_off_axis_deg);
  const Pressures direction = drawPressureDirection(draw);
  const double scale = pressureScaleFor(shape, from, t.alpha, direction, max_kpa, goal_deg);
  if (scale < 0.0) return false;
  t.pressures_kpa = scale * direction;
  at = shape.tipPose(t.alpha, t.pressures_kpa);
  t.off_axis_deg = offAxisDeg(from, at.p_BaseTip_Base);
  t.distance_m = (at.p_BaseTip_Base - from.p_BaseTip_Base).norm();
  t.p_DesignationTip_Base = from.p_BaseTip_Base;
  t.expected_time_s = o.growth_start_s + (t.alpha - s.growth.initial_alpha) / s.growth.rate_per_s;
  return t.off_axis_deg >= o.min_off_axis_deg && t.off_axis_deg <= o.max_off_axis_deg &&
         t.distance_m >= o.min_target_distance_radii * o.reach_radius_m &&
         clearOfPlanes(s, at.p_BaseTip_Base, o.plane_clearance_m) && clearOfReached(from, at.p_BaseTip_Base, reached);
}

/// How the base scenario's lights and markers look (its first target of each kind), before
/// the drawn room and robot scale them.
struct TargetLooks {
  sim::LightSpec light;
  sim::MarkerSpec marker;
};

TargetLooks baseTargetLooks(const sim::Scenario& base) {
  TargetLooks looks;
  looks.light.intensity = 30.0;
  looks.marker.radius_m = 0.025;
  bool light_seen = false, marker_seen = false;
  for (const sim::TargetSpec& t : base.targets) {
    if (t.kind == sim::TargetKind::kLight && !light_seen) looks.light = t.light, light_seen = true;
    if (t.kind == sim::TargetKind::kMarker && !marker_seen) looks.marker = t.marker, marker_seen = true;
  }
  return looks;
}

/// Draws the targets in sequence from the start pose. Each gets an equal share of the growth
/// left for the targets still planned (so an early target drawn late leaves the others
/// room); when one cannot be placed, one target fewer is planned and it is drawn again with
/// a larger share.
void drawTargets(Draw& draw, const GeneratorOptions& o, const TargetLooks& looks, double marker_scale,
                 GeneratedScenario& g) {
  sim::Scenario& s = g.scenario;
  TrueRobotShape shape(s);
  const double alpha_max = s.truth.limits.alpha_max;
  g.targets_drawn = draw.integer(o.targets_min, o.targets_max);
  int planned = g.targets_drawn;
  TipPose from = shape.tipPose(s.growth.initial_alpha, Pressures::Zero());
  std::optional<ReachedTarget> reached;
  double previous_alpha = s.growth.initial_alpha;
  while (static_cast<int>(g.targets.size()) < planned) {
    const double alpha_hi = previous_alpha + (alpha_max - previous_alpha) / (planned - static_cast<int>(g.targets.size()));
    bool placed = false;
    DrawnTarget t;
    TipPose at;
    for (int attempt = 0; attempt < o.max_draws_per_target && !placed && previous_alpha + o.min_alpha_step <= alpha_hi;
         ++attempt) {
      placed = drawTarget(draw, o, s, shape, from, reached, previous_alpha, alpha_hi, t, at);
    }
    if (!placed) {
      --planned;
      continue;
    }
    sim::TargetSpec& spec = s.targets.emplace_back();
    spec.name = "target_" + std::to_string(g.targets.size() + 1);
    spec.position_m = at.p_BaseTip_Base;
    spec.reach_radius_m = o.reach_radius_m;
    spec.kind = draw.chance(o.light_probability) ? sim::TargetKind::kLight : sim::TargetKind::kMarker;
    g.targets.push_back(t);
    from = designationPoseAfter(from.p_BaseTip_Base, at.p_BaseTip_Base, o.reach_radius_m);
    reached = ReachedTarget{at.p_BaseTip_Base, spec.kind == sim::TargetKind::kLight ? looks.light.radius_m
                                                                                     : marker_scale * looks.marker.radius_m};
    previous_alpha = t.alpha;
  }
  if (g.targets.empty()) {
    throw InvalidInput("generator: no target could be placed for scenario " + std::to_string(g.index) +
                       " (start alpha " + formatNumber(s.growth.initial_alpha) + "): the options leave no reachable target");
  }
}

/// Appearances (kept from the base scenario's first target of each kind where it has one),
/// switch rules and the hidden interval.
void dressTargets(Draw& draw, const GeneratorOptions& o, const TargetLooks& looks, GeneratedScenario& g) {
  const sim::LightSpec& light = looks.light;
  const sim::MarkerSpec& marker = looks.marker;
  static const sim::Rgb kMarkerColours[] = {{0.85f, 0.10f, 0.10f}, {0.10f, 0.75f, 0.20f}, {0.15f, 0.30f, 0.90f}};
  std::vector<sim::TargetSpec>& targets = g.scenario.targets;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    sim::TargetSpec& t = targets[k];
    t.light = light;
    t.light.position_m = t.position_m;
    t.marker = marker;
    t.marker.position_m = t.position_m;
    t.marker.rgb = kMarkerColours[k % 3];
    if (k + 1 < targets.size()) t.switch_rule = sim::SwitchRule::kWhenReached;
  }
  if (!draw.chance(o.hidden_probability)) return;
  g.hidden_target = draw.integer(0, static_cast<int>(targets.size()) - 1);
  const double designated_s = g.hidden_target == 0 ? o.growth_start_s : g.targets[g.hidden_target - 1].expected_time_s;
  const double reached_s = g.targets[g.hidden_target].expected_time_s;
  const double from_s = designated_s + draw.uniform(0.2, 0.7) * (reached_s - designated_s);
  targets[g.hidden_target].hidden_intervals.push_back({from_s, from_s + draw.uniform(o.hidden_min_s, o.hidden_max_s)});
}

std::string number(double v) { return formatNumber(v); }

std::string vectorText(const Eigen::Vector3d& v) {
  return "[" + number(v[0]) + ", " + number(v[1]) + ", " + number(v[2]) + "]";
}

std::string rgbText(const sim::Rgb& c) {  // floats: three decimals, not their double expansion
  auto channel = [](float v) { return number(std::round(static_cast<double>(v) * 1000.0) / 1000.0); };
  return "[" + channel(c.r) + ", " + channel(c.g) + ", " + channel(c.b) + "]";
}

std::string targetYaml(const sim::TargetSpec& t) {
  std::ostringstream out;
  out << "  - {name: " << t.name << ", kind: " << (t.kind == sim::TargetKind::kLight ? "light" : "marker")
      << ", position_m: " << vectorText(t.position_m) << ", reach_radius_m: " << number(t.reach_radius_m);
  if (t.kind == sim::TargetKind::kLight) {
    out << ", radius_m: " << number(t.light.radius_m) << ", intensity: " << number(t.light.intensity)
        << ", rgb: " << rgbText(t.light.rgb);
  } else {
    out << ", radius_m: " << number(t.marker.radius_m) << ", rgb: " << rgbText(t.marker.rgb);
  }
  if (t.switch_rule == sim::SwitchRule::kWhenReached) out << ", switch_when_reached: true";
  if (!t.hidden_intervals.empty()) {
    out << ", hidden_intervals: [";
    for (std::size_t i = 0; i < t.hidden_intervals.size(); ++i) {
      out << (i ? ", " : "") << "{from_s: " << number(t.hidden_intervals[i].from_s)
          << ", to_s: " << number(t.hidden_intervals[i].to_s) << "}";
    }
    out << "]";
  }
  out << "}\n";
  return out.str();
}

/// A block of the base file as YAML text under its key (flow style inside).
std::string copiedBlock(const YAML::Node& base, const std::string& key) {
  if (!base[key]) return "";
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << key << YAML::Value << base[key] << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

/// The base scene without what could hide or imitate a target (boxes, tunnels, scene lights
/// and markers): planes and lighting only.
YAML::Node planesOnlyScene(const YAML::Node& base) {
  YAML::Node scene = YAML::Clone(base["scene"]);
  for (const char* key : {"boxes", "tunnels", "lights", "markers"}) scene.remove(key);
  return scene;
}

}  // namespace

void GeneratorOptions::validate() const {
  require(std::isfinite(stiffness_spread) && stiffness_spread >= 0.0 && stiffness_spread < 0.9, "stiffness_spread", "must be in [0, 0.9)");
  require(std::isfinite(spam_angle_spread_deg) && spam_angle_spread_deg >= 0.0 && spam_angle_spread_deg <= 45.0,
          "spam_angle_spread_deg", "must be in [0, 45]");
  require(std::isfinite(length_spread) && length_spread >= 0.0 && length_spread < 0.05, "length_spread", "must be in [0, 0.05)");
  requireRange(start_alpha_min, start_alpha_max, "start_alpha");
  require(start_alpha_min > 0.0, "start_alpha_min", "must be > 0");
  requireRange(growth_rate_min_per_s, growth_rate_max_per_s, "growth_rate_per_s");
  require(growth_rate_min_per_s > 0.0, "growth_rate_min_per_s", "must be > 0 (targets are reached by growing)");
  requireRange(0.0, spin_rate_max_deg_per_s, "spin_rate_max_deg_per_s");
  requireRange(0.0, spin_random_walk_max_deg_per_sqrt_s, "spin_random_walk_max_deg_per_sqrt_s");
  require(targets_min >= 1 && targets_min <= targets_max && targets_max <= 10, "targets", "must be 1 <= min <= max <= 10");
  require(light_probability >= 0.0 && light_probability <= 1.0, "light_probability", "must be in [0, 1]");
  require(hidden_probability >= 0.0 && hidden_probability <= 1.0, "hidden_probability", "must be in [0, 1]");
  requireRange(hidden_min_s, hidden_max_s, "hidden_s");
  requireRange(min_off_axis_deg, max_off_axis_deg, "off_axis_deg");
  require(max_off_axis_deg < 85.0, "max_off_axis_deg", "must be < 85 (in view)");
  require(max_pressure_fraction > 0.0 && max_pressure_fraction <= 1.0, "max_pressure_fraction", "must be in (0, 1]");
  require(std::isfinite(min_alpha_step) && min_alpha_step > 0.0, "min_alpha_step", "must be > 0");
  require(std::isfinite(min_target_distance_radii) && min_target_distance_radii >= 1.0, "min_target_distance_radii", "must be >= 1");
  require(std::isfinite(reach_radius_m) && reach_radius_m > 0.0, "reach_radius_m", "must be > 0");
  require(std::isfinite(plane_clearance_m) && plane_clearance_m >= 0.0, "plane_clearance_m", "must be >= 0");
  require(std::isfinite(growth_start_s) && growth_start_s >= 0.0, "growth_start_s", "must be >= 0");
  require(std::isfinite(overgrow_alpha) && overgrow_alpha >= 0.0, "overgrow_alpha", "must be >= 0");
  require(std::isfinite(settle_s) && settle_s >= 0.0, "settle_s", "must be >= 0");
  require(max_draws_per_target >= 1, "max_draws_per_target", "must be >= 1");
}

TrueRobotShape::TrueRobotShape(const sim::Scenario& scenario)
    : backbone_(scenario.truth, scenario.physics, scenario.effects.spam_saturation), load_(sim::backboneLoadOf(scenario)) {}

TipPose TrueRobotShape::tipPose(double alpha, const Pressures& pressures_kpa) {
  backbone_.solve(alpha, pressures_kpa, load_);
  return backbone_.tipPose();
}

double offAxisDeg(const TipPose& pose, const Eigen::Vector3d& p_Base) {
  const Eigen::Vector3d bearing = (p_Base - pose.p_BaseTip_Base).normalized();
  const double cosine = std::clamp(bearing.dot(pose.R_BaseTip.col(2)), -1.0, 1.0);
  return std::acos(cosine) / kRadPerDeg;
}

TipPose designationPoseAfter(const Eigen::Vector3d& p_DesignatedFrom_Base, const Eigen::Vector3d& p_Reached_Base,
                             double reach_radius_m) {
  const Eigen::Vector3d approach_Base = (p_Reached_Base - p_DesignatedFrom_Base).normalized();
  TipPose pose;
  pose.p_BaseTip_Base = p_Reached_Base - reach_radius_m * approach_Base;
  pose.R_BaseTip = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), approach_Base).toRotationMatrix();
  return pose;
}

GeneratedScenario generateScenario(const sim::Scenario& base, const GeneratorOptions& o, std::uint64_t sweep_seed,
                                   int index) {
  ScenarioFamily family;
  family.generator = o;
  return generateScenario(base, family, sweep_seed, index);
}

namespace {

/// The generator's options for the drawn model and camera: targets within the camera's view
/// (view_margin of its in-view half angle) and reach radii of at least
/// reach_radius_per_length of the model's length.
GeneratorOptions optionsFor(const GeneratorOptions& o, const sim::Scenario& s) {
  GeneratorOptions fitted = o;
  fitted.max_off_axis_deg = std::min(o.max_off_axis_deg, o.view_margin * inViewHalfAngleDeg(s.camera));
  fitted.min_off_axis_deg = std::min(o.min_off_axis_deg, 0.5 * fitted.max_off_axis_deg);
  fitted.reach_radius_m = std::max(o.reach_radius_m, o.reach_radius_per_length * s.robot.backbone.equilibrium_length_m);
  return fitted;
}

/// The base scenario without what the generator draws: targets, clutter, open loop.
void clearDrawnParts(sim::Scenario& s, std::uint64_t sweep_seed, int index) {
  s.name = "evaluate_" + std::to_string(sweep_seed) + "_" + std::to_string(index);
  s.targets.clear();
  s.scene.boxes.clear();
  s.scene.tunnels.clear();
  s.scene.lights.clear();
  s.scene.markers.clear();
  s.open_loop = sim::OpenLoopSpec{};
  s.initial_spam_pressures_kpa = Pressures::Zero();
  s.effects = sim::Effects{true, true, true, true};
}

void drawGrowthAndSpin(Draw& draw, const GeneratorOptions& o, sim::Scenario& s) {
  const double alpha_lo = std::max(o.start_alpha_min, s.truth.limits.alpha_min);
  const double alpha_hi = std::min(o.start_alpha_max, s.truth.limits.alpha_max - o.min_alpha_step);
  s.growth.initial_alpha = draw.uniform(alpha_lo, std::max(alpha_lo, alpha_hi));
  s.growth.rate_per_s = draw.uniform(o.growth_rate_min_per_s, o.growth_rate_max_per_s);
  s.growth.start_s = o.growth_start_s;
  s.spin = sim::SpinModel{};
  s.spin.rate_deg_per_s = (draw.chance(0.5) ? 1.0 : -1.0) * draw.uniform(0.0, o.spin_rate_max_deg_per_s);
  s.spin.random_walk_deg_per_sqrt_s = draw.uniform(0.0, o.spin_random_walk_max_deg_per_sqrt_s);
}

/// Target appearances for the drawn room and robot: lights as bright as the lighting class
/// says, markers scaled by marker_scale.
void fitTargetAppearance(sim::Scenario& s, double light_factor, double marker_scale) {
  for (sim::TargetSpec& t : s.targets) {
    t.light.intensity *= light_factor;
    t.marker.radius_m *= marker_scale;
  }
}

}  // namespace

GeneratedScenario generateScenario(const sim::Scenario& base, const ScenarioFamily& family, std::uint64_t sweep_seed,
                                   int index) {
  family.validate();
  Draw draw(sweep_seed, index), family_draw(sweep_seed, index, DrawStream::kFamily);
  GeneratedScenario g;
  g.sweep_seed = sweep_seed;
  g.index = index;
  g.drew_model_robot = family.draws_model_robot;
  g.drew_camera = family.draws_camera;
  g.drew_room = family.draws_room;
  g.drew_clutter = family.draws_clutter;
  sim::Scenario& s = g.scenario;
  s = base;
  clearDrawnParts(s, sweep_seed, index);
  if (family.draws_model_robot) drawModelRobot(family_draw, family.model_robot, s, g.classes);
  if (family.draws_camera) drawCamera(family_draw, family.camera, s, g.classes);
  const double light_factor = family.draws_room ? drawRoom(family_draw, family.room, s, g.classes) : 1.0;
  const GeneratorOptions o = optionsFor(family.generator, s);
  g.robot = drawRobot(draw, o, s.robot, s.truth);
  s.seed = draw.raw() % 1'000'000'000ULL;
  drawGrowthAndSpin(draw, o, s);
  // Markers as large against the reach radius as on the base robot: a reached marker fills the
  // same share of the view on every robot (scaled with the length alone, a marker as large as
  // the reach radius filled the whole view once reached and hid the next target).
  const TargetLooks looks = baseTargetLooks(base);
  const double marker_scale = o.reach_radius_m / family.generator.reach_radius_m;
  drawTargets(draw, o, looks, marker_scale, g);
  dressTargets(draw, o, looks, g);
  fitTargetAppearance(s, light_factor, marker_scale);
  if (family.draws_clutter) drawClutter(family_draw, family.clutter, g, g.classes);
  const double alpha_end = std::min(g.targets.back().alpha + o.overgrow_alpha, s.truth.limits.alpha_max);
  s.growth.stop_s = o.growth_start_s + (alpha_end - s.growth.initial_alpha) / s.growth.rate_per_s;
  s.duration_s = s.growth.stop_s + o.settle_s;
  s.validate();
  return g;
}

std::string generatedScenarioYaml(const GeneratedScenario& g, const std::string& base_yaml_text,
                                  const ScenarioFileNames& files) {
  const sim::Scenario& s = g.scenario;
  const YAML::Node base = YAML::Load(base_yaml_text);
  std::ostringstream out;
  out << "# Drawn by `vine evaluate` (sweep seed " << g.sweep_seed << ", scenario " << g.index << ") around "
      << s.robot_path << ".\n# Rerun: vine demo --lockstep --scenario THIS_FILE. True robot (" << files.truth_file
      << "): K x" << number(g.robot.axial_stiffness_ratio) << ", kappa x" << number(g.robot.bending_stiffness_ratio)
      << ", l_eq x" << number(g.robot.equilibrium_length_ratio) << ".\n# Targets drawn " << g.targets_drawn
      << ", placed " << g.targets.size() << "; each the true tip at (alpha, sPAM kPa), off the axis where designated:\n";
  for (std::size_t k = 0; k < g.targets.size(); ++k) {
    const DrawnTarget& t = g.targets[k];
    out << "#   " << s.targets[k].name << ": alpha " << number(t.alpha) << ", p " << vectorText(t.pressures_kpa) << ", "
        << number(t.off_axis_deg) << " deg off the axis, " << number(t.distance_m) << " m from the tip, expected at "
        << number(t.expected_time_s) << " s\n";
  }
  if (!g.classes.empty()) {
    out << "# Drawn from the family:";
    for (const auto& [key, label] : g.classes) out << " " << key << " " << label << ";";
    out << "\n";
  }
  out << "name: " << s.name << "\n"
      << "robot: " << files.robot_file << "\n"
      << "truth: " << files.truth_file << "\n"
      << "physics: " << files.physics_file << "\n"
      << "camera: " << files.camera_file << "\n"
      << "duration_s: " << number(s.duration_s) << "\n"
      << "seed: " << s.seed << "\n"
      << (g.drew_room ? sim::scenarioBlockYaml(s.base_pose) : copiedBlock(base, "base_pose"))
      << "growth: {initial_alpha: " << number(s.growth.initial_alpha) << ", rate_per_s: " << number(s.growth.rate_per_s)
      << ", start_s: " << number(s.growth.start_s) << ", stop_s: " << number(s.growth.stop_s)
      << ", main_tube_kpa: " << number(s.growth.main_tube_kpa) << "}\n"
      << "spin: {initial_deg: 0.0, rate_deg_per_s: " << number(s.spin.rate_deg_per_s)
      << ", random_walk_deg_per_sqrt_s: " << number(s.spin.random_walk_deg_per_sqrt_s) << "}\n"
      << "targets:                               # Base frame\n";
  for (const sim::TargetSpec& t : s.targets) out << targetYaml(t);
  if (g.drew_room || g.drew_clutter) {
    out << sim::scenarioBlockYaml(s.scene);
  } else if (base["scene"]) {
    YAML::Node scene_only;
    scene_only["scene"] = planesOnlyScene(base);
    out << copiedBlock(scene_only, "scene");
  }
  if (g.drew_clutter) out << sim::scenarioBlockYaml(s.contact);
  out << (g.drew_camera ? sim::scenarioBlockYaml(s.camera_effects) : copiedBlock(base, "camera_effects"));
  out << (g.drew_room ? sim::scenarioBlockYaml(s.noise) : copiedBlock(base, "noise"))
      << "effects: {gravity: true, tip_mass: true, spam_saturation: true, hysteresis: true}\n"
      << copiedBlock(base, "imu_mount_rpy_deg");
  for (const char* key : {"physics_step_us", "shape_period_us", "imu_rate_hz"}) out << copiedBlock(base, key);
  return out.str();
}

}  // namespace vine::experiments
