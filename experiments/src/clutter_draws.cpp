// Clutter around the drawn targets (ClutterDraw in scenario_family.hpp): distractor lights
// and markers, obstacle boxes, a wall and a tunnel, each placed by rejection so that every
// target stays reachable (nothing within the clearance of the true robot's body on its way)
// and visible (nothing on the line of sight from where the target is designated).
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "family_draws.hpp"
#include "vine/angles.hpp"

namespace vine::experiments {
namespace {

/// What the clutter must keep clear, in the base frame.
struct Keepout {
  std::vector<Eigen::Vector3d> body_Base;  // the true body's nodes along its way
  struct Sight {
    Eigen::Vector3d from, to;              // designation tip -> target
  };
  std::vector<Sight> sights;
  std::vector<Eigen::Vector3d> targets_Base;
  double body_radius_m = 0.0;
};

/// The body along the drawn path: from the start pose to each target in turn, (alpha, p)
/// interpolated linearly, `steps` poses a leg.
Keepout keepoutOf(GeneratedScenario& g) {
  const sim::Scenario& s = g.scenario;
  TrueRobotShape shape(s);
  Keepout k;
  k.body_radius_m = 0.5 * s.truth.backbone.diameter_m;
  double alpha = s.growth.initial_alpha;
  Pressures p = Pressures::Zero();
  constexpr int kSteps = 6;
  for (std::size_t t = 0; t < g.targets.size(); ++t) {
    for (int i = 0; i <= kSteps; ++i) {
      const double f = static_cast<double>(i) / kSteps;
      const double a = alpha + f * (g.targets[t].alpha - alpha);
      const Pressures q = p + f * (g.targets[t].pressures_kpa - p);
      shape.tipPose(a, q);
      const std::vector<Eigen::Vector3d>& nodes = shape.bodyNodes();
      k.body_Base.insert(k.body_Base.end(), nodes.begin(), nodes.end());
    }
    k.sights.push_back({g.targets[t].p_DesignationTip_Base, s.targets[t].position_m});
    k.targets_Base.push_back(s.targets[t].position_m);
    alpha = g.targets[t].alpha;
    p = g.targets[t].pressures_kpa;
  }
  return k;
}

double angleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * kDegPerRad;
}

Eigen::Vector3d worldFromBase(const sim::Scenario& s, const Eigen::Vector3d& p_Base) {
  return s.base_pose.p_WorldBase_World + s.base_pose.R_WorldBase * p_Base;
}

bool inFrontOfPlanes(const sim::Scenario& s, const Eigen::Vector3d& p_World, double clearance_m) {
  return std::all_of(s.scene.planes.begin(), s.scene.planes.end(), [&](const sim::PlaneSpec& plane) {
    return (p_World - plane.point_world_m).dot(plane.normal_world.normalized()) >= clearance_m;
  });
}

/// A point of the room in front of the robot (base frame): ahead up to 1.3 lengths, across
/// up to 0.8 lengths either way.
Eigen::Vector3d drawRoomPoint(Draw& draw, double length_m) {
  return {draw.uniform(-0.8, 0.8) * length_m, draw.uniform(-0.8, 0.8) * length_m, draw.uniform(0.15, 1.3) * length_m};
}

/// A point object (light or marker) of radius r at p_Base: clear of the body, the sights and
/// the targets' bearings where they are designated.
bool pointObjectFits(const Keepout& k, const ClutterDraw& o, const Eigen::Vector3d& p_Base, double radius_m) {
  const double clearance = k.body_radius_m + o.path_clearance_m + radius_m;
  for (const Eigen::Vector3d& node : k.body_Base) {
    if ((node - p_Base).norm() < clearance) return false;
  }
  for (const Keepout::Sight& sight : k.sights) {
    if (angleBetweenDeg(p_Base - sight.from, sight.to - sight.from) < o.min_separation_deg) return false;
  }
  return true;
}

/// Distance from p to the box (0 inside).
double distanceToBox(const Eigen::Vector3d& p_Base, const Eigen::Vector3d& centre_Base, const Eigen::Matrix3d& R_BaseBox,
                     const Eigen::Vector3d& half_m) {
  const Eigen::Vector3d local = R_BaseBox.transpose() * (p_Base - centre_Base);
  return (local.cwiseAbs() - half_m).cwiseMax(0.0).norm();
}

bool boxFits(const Keepout& k, const ClutterDraw& o, const Eigen::Vector3d& centre_Base, const Eigen::Matrix3d& R_BaseBox,
             const Eigen::Vector3d& half_m) {
  const double clearance = k.body_radius_m + o.path_clearance_m;
  for (const Eigen::Vector3d& node : k.body_Base) {
    if (distanceToBox(node, centre_Base, R_BaseBox, half_m) < clearance) return false;
  }
  constexpr int kSightSamples = 24;
  for (const Keepout::Sight& sight : k.sights) {
    for (int i = 0; i <= kSightSamples; ++i) {
      const Eigen::Vector3d p = sight.from + (sight.to - sight.from) * (static_cast<double>(i) / kSightSamples);
      if (distanceToBox(p, centre_Base, R_BaseBox, half_m) < o.path_clearance_m) return false;
    }
  }
  return true;
}

const sim::Rgb kOtherColours[] = {{0.90f, 0.80f, 0.10f}, {0.80f, 0.15f, 0.80f}, {0.10f, 0.80f, 0.80f}, {0.95f, 0.50f, 0.10f}};

/// The colour of the first marker target (a same-colour decoy copies it), else red.
sim::Rgb targetMarkerColour(const sim::Scenario& s) {
  for (const sim::TargetSpec& t : s.targets) {
    if (t.kind == sim::TargetKind::kMarker) return t.marker.rgb;
  }
  return {0.85f, 0.10f, 0.10f};
}

double typicalLightIntensity(const sim::Scenario& s) {
  for (const sim::TargetSpec& t : s.targets) {
    if (t.kind == sim::TargetKind::kLight) return t.light.intensity;
  }
  return 30.0;
}

template <typename Fits>
bool placePoint(Draw& draw, const ClutterDraw& o, const sim::Scenario& s, Fits fits, Eigen::Vector3d& p_World) {
  const double length_m = s.robot.backbone.equilibrium_length_m;
  for (int attempt = 0; attempt < o.max_draws_per_item; ++attempt) {
    const Eigen::Vector3d p_Base = drawRoomPoint(draw, length_m);
    p_World = worldFromBase(s, p_Base);
    if (inFrontOfPlanes(s, p_World, 0.05) && fits(p_Base)) return true;
  }
  return false;
}

int addLights(Draw& draw, const ClutterDraw& o, const Keepout& k, sim::Scenario& s) {
  const int wanted = draw.integer(0, o.max_lights);
  int placed = 0;
  const double intensity = typicalLightIntensity(s);
  for (int i = 0; i < wanted; ++i) {
    sim::LightSpec light;
    light.name = "distractor_light_" + std::to_string(i + 1);
    light.radius_m = 0.01;
    light.intensity = intensity * draw.uniform(0.5, 1.2);
    if (!placePoint(draw, o, s, [&](const Eigen::Vector3d& p) { return pointObjectFits(k, o, p, light.radius_m); },
                    light.position_m)) {
      continue;
    }
    s.scene.lights.push_back(light);
    ++placed;
  }
  return placed;
}

int addMarkers(Draw& draw, const ClutterDraw& o, const Keepout& k, sim::Scenario& s, bool same_colour) {
  const int wanted = draw.integer(0, same_colour ? o.max_markers_same_colour : o.max_markers_other_colour);
  int placed = 0;
  for (int i = 0; i < wanted; ++i) {
    sim::MarkerSpec marker;
    marker.name = std::string(same_colour ? "decoy_marker_" : "other_marker_") + std::to_string(i + 1);
    marker.radius_m = draw.uniform(0.6, 1.2) * 0.025;
    marker.rgb = same_colour ? targetMarkerColour(s) : kOtherColours[draw.integer(0, 3)];
    auto fits = [&](const Eigen::Vector3d& p) {
      if (!pointObjectFits(k, o, p, marker.radius_m)) return false;
      if (!same_colour) return true;
      return std::all_of(k.targets_Base.begin(), k.targets_Base.end(),
                         [&](const Eigen::Vector3d& t) { return (t - p).norm() >= o.same_colour_min_distance_m; });
    };
    if (!placePoint(draw, o, s, fits, marker.position_m)) continue;
    s.scene.markers.push_back(marker);
    ++placed;
  }
  return placed;
}

/// A box (or, with `wall`, a thin wide slab) beside the robot's way.
bool addBox(Draw& draw, const ClutterDraw& o, const Keepout& k, sim::Scenario& s, bool wall, int number) {
  const double length_m = s.robot.backbone.equilibrium_length_m;
  for (int attempt = 0; attempt < o.max_draws_per_item; ++attempt) {
    const Eigen::Vector3d centre_Base = drawRoomPoint(draw, length_m);
    const Eigen::Vector3d half_m =
        wall ? Eigen::Vector3d(0.01, draw.uniform(0.3, 0.6) * length_m, draw.uniform(0.3, 0.6) * length_m)
             : Eigen::Vector3d(draw.uniform(0.04, 0.15), draw.uniform(0.04, 0.15), draw.uniform(0.04, 0.15)) * length_m;
    const Eigen::Matrix3d R_BaseBox = Eigen::AngleAxisd(draw.uniform(0.0, 2.0 * kPi), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    if (!boxFits(k, o, centre_Base, R_BaseBox, half_m)) continue;
    sim::BoxSpec box;
    box.name = std::string(wall ? "wall_" : "box_") + std::to_string(number);
    box.center_world_m = worldFromBase(s, centre_Base);
    box.R_WorldBox = s.base_pose.R_WorldBase * R_BaseBox;
    box.half_size_m = half_m;
    box.rgb = wall ? sim::Rgb{0.62f, 0.60f, 0.56f} : sim::Rgb{0.40f, 0.36f, 0.30f};
    s.scene.boxes.push_back(box);
    return true;
  }
  return false;
}

/// A tunnel from just behind the base along its axis, around the body's first part: as long
/// as a drawn share of the start length, as wide as that part of the body needs.
bool addTunnel(Draw& draw, const ClutterDraw& o, const Keepout& k, sim::Scenario& s) {
  const double start_length_m = s.growth.initial_alpha * s.robot.backbone.equilibrium_length_m;
  const double length_m = draw.uniform(0.3, 0.8) * start_length_m;
  double radius_m = 0.0;
  for (const Eigen::Vector3d& node : k.body_Base) {
    if (node.z() <= length_m) radius_m = std::max(radius_m, node.head<2>().norm());
  }
  radius_m += k.body_radius_m + o.path_clearance_m + s.contact.tunnel_wall_m;
  for (const Keepout::Sight& sight : k.sights) {  // nothing seen through the tunnel's wall
    for (int i = 0; i <= 24; ++i) {
      const Eigen::Vector3d p = sight.from + (sight.to - sight.from) * (i / 24.0);
      if (p.z() <= length_m && p.head<2>().norm() >= radius_m - o.path_clearance_m) return false;
    }
  }
  sim::TunnelSpec tunnel;
  tunnel.name = "tunnel";
  tunnel.start_world_m = worldFromBase(s, Eigen::Vector3d(0.0, 0.0, -0.02));
  tunnel.end_world_m = worldFromBase(s, Eigen::Vector3d(0.0, 0.0, length_m));
  tunnel.radius_m = radius_m;
  tunnel.rgb = {0.55f, 0.50f, 0.42f};
  tunnel.inner_rgb = {0.42f, 0.38f, 0.32f};
  tunnel.ring_m = 0.05;
  s.scene.tunnels.push_back(tunnel);
  return true;
}

}  // namespace

void drawClutter(Draw& draw, const ClutterDraw& o, GeneratedScenario& g, FamilyClasses& classes) {
  sim::Scenario& s = g.scenario;
  const Keepout keepout = keepoutOf(g);
  const int lights = addLights(draw, o, keepout, s);
  const int markers = addMarkers(draw, o, keepout, s, false) + addMarkers(draw, o, keepout, s, true);
  int obstacles = 0;
  const int boxes = draw.integer(0, o.max_boxes);
  for (int i = 0; i < boxes; ++i) obstacles += addBox(draw, o, keepout, s, false, i + 1);
  if (draw.chance(o.wall_probability)) obstacles += addBox(draw, o, keepout, s, true, 1);
  const bool tunnel = draw.chance(o.tunnel_probability) && addTunnel(draw, o, keepout, s);
  if (obstacles > 0 || tunnel) s.contact.enabled = true;
  std::string label = tunnel ? "tunnel" : obstacles > 0 ? "obstacles" : lights + markers > 0 ? "distractors" : "none";
  if (tunnel && obstacles > 0) label = "tunnel and obstacles";
  classes.push_back({"clutter", label});
}

}  // namespace vine::experiments
