// Contact of the backbone with the scene (sim/contact.hpp): contact off is exactly
// the simulator before contact existed; a robot grown against a wall bends along it without
// penetrating; one grown through a tunnel follows its axis; a resting contact's energy does
// not grow; material laid along an obstacle stays put while the robot grows (tip eversion).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <optional>

#include "sim_test_support.hpp"

namespace vine::sim {
namespace {

using testing::shippedScenario;

/// FNV-1a over the bytes of every backbone node, tip pose and beta, each physics tick.
struct TrajectoryHash {
  std::uint64_t value = 1469598103934665603ull;
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) value = (value ^ p[i]) * 1099511628211ull;
  }
  void add(const GroundTruth& t) {
    for (const Eigen::Vector3d& p : t.p_BaseNode_Base) add(p.data(), 3 * sizeof(double));
    add(t.tip.R_BaseTip.data(), 9 * sizeof(double));
    add(&t.beta_rad, sizeof t.beta_rad);
    add(&t.alpha, sizeof t.alpha);
  }
};

/// Fig. 18's scene (a tunnel, walls, floor) under gravity, hysteresis and saturation: 3 s of
/// growth with moving set-points, hashed tick by tick.
std::uint64_t fig18OpenLoopHash(const Scenario& scenario) {
  Simulator sim(scenario);
  sim.setGrowthRate(0.05);
  TrajectoryHash hash;
  for (int k = 1; k <= 3000; ++k) {
    const double t = 1e-3 * k;
    sim.setPressureSetpoints({Pressures(3.0 + 2.0 * std::sin(t), 2.0 + 2.0 * std::cos(0.7 * t), 1.0), 13.8});
    sim.step(1e-3);
    hash.add(sim.groundTruth());
  }
  return hash.value;
}

// The hash was recorded with the simulator as it was before contact existed (commit 128f2ad);
// with contact off (the default) every tick must give the same bytes.
TEST(Contact, OffGivesExactlyTheTrajectoriesOfTheSimulatorWithoutContact) {
  const Scenario scenario = shippedScenario("fig18_tunnel_to_light.yaml");
  const std::uint64_t hash = fig18OpenLoopHash(scenario);
  std::cout << "trajectory hash " << std::hex << hash << std::dec << "\n";
  EXPECT_EQ(hash, 0xfed395a39b7c5cc0ull);  // gcc 12, x86-64, the project's flags
}


constexpr double kPenetrationToleranceM = 5e-4;  // stated tolerance: half a millimetre

/// A black world with Base = World, no gravity, no noise; contact on with the given friction.
Scenario contactScenario(double friction) {
  Scenario s = testing::darkScenario();
  s.base_pose = BasePose{};
  s.contact.enabled = true;
  s.contact.friction = friction;
  return s;
}

/// A wall (half-space y >= wall_y) beside the straight robot; sPAM 1 (psi = 90 deg) bends
/// the robot toward +y, into it.
PlaneSpec wallAt(double wall_y) {
  PlaneSpec wall;
  wall.name = "wall";
  wall.point_world_m = Eigen::Vector3d(0.0, wall_y, 0.0);
  wall.normal_world = -Eigen::Vector3d::UnitY();
  wall.axis_world = Eigen::Vector3d::UnitZ();
  return wall;
}

/// Points of the backbone: the nodes and 7 points between each pair, on the segment arcs.
std::vector<Eigen::Vector3d> densePoints(const DiscreteBackbone& backbone) {
  std::vector<Eigen::Vector3d> points;
  const Eigen::VectorXd& X = backbone.coordinates();
  for (int j = 0; j < backbone.segments(); ++j) {
    for (int m = 0; m < 8; ++m) {
      const Eigen::Vector3d x = X.segment<3>(3 * j) * (m / 8.0);
      points.push_back(backbone.p_BaseNode_Base()[j] + backbone.R_BaseNode()[j] * tipPositionFromArcCoordinates(x));
    }
  }
  points.push_back(backbone.p_BaseNode_Base().back());
  return points;
}

/// Curvature theta_j / l_j of each segment [1/m].
std::vector<double> segmentCurvatures(const DiscreteBackbone& backbone) {
  std::vector<double> curvature;
  const Eigen::VectorXd& X = backbone.coordinates();
  for (int j = 0; j < backbone.segments(); ++j) curvature.push_back(X.segment<2>(3 * j + 1).norm() / X[3 * j]);
  return curvature;
}

/// Where material at arc length sigma (of everted tube, from the base) is now.
Eigen::Vector3d materialPoint(const DiscreteBackbone& backbone, double alpha, double l_eq, double sigma_m) {
  const double position = sigma_m / (alpha * l_eq) * backbone.segments();
  const int j = std::min(static_cast<int>(position), backbone.segments() - 1);
  const Eigen::Vector3d x = backbone.coordinates().segment<3>(3 * j) * (position - j);
  return backbone.p_BaseNode_Base()[j] + backbone.R_BaseNode()[j] * tipPositionFromArcCoordinates(x);
}

// Grown from 13 cm to 42 cm with sPAM 1 at 6 kPa (free, the robot bends about 75 degrees
// toward +y) beside a wall at y = 5 cm: the tip comes to rest on the wall and no point of the
// tube's surface is more than the tolerance inside it; the tip's push makes the curvature far
// from constant (the moment it adds is largest at the base). Without contact, the same robot
// goes through the wall.
TEST(Contact, ARobotBentTowardAWallRestsOnItWithoutPenetrating) {
  for (double friction : {0.0, 0.3}) {
    Scenario s = contactScenario(friction);
    const double wall_y = 0.05, radius = 0.5 * s.truth.backbone.diameter_m;
    s.scene.planes.push_back(wallAt(wall_y));
    s.growth.initial_alpha = 0.3;
    Simulator sim(s);
    sim.setPressureSetpoints({Pressures(6.0, 0.0, 0.0), 13.8});
    sim.setGrowthRate(0.1);
    double deepest_m = -1.0, deepest_reported_m = 0.0;
    for (int k = 0; k < 80; ++k) {
      sim.step(0.1);
      for (const Eigen::Vector3d& p : densePoints(sim.backbone())) deepest_m = std::max(deepest_m, p.y() + radius - wall_y);
      for (const ContactPoint& c : sim.groundTruth().contacts) deepest_reported_m = std::max(deepest_reported_m, c.penetration_m);
    }
    ASSERT_DOUBLE_EQ(sim.groundTruth().alpha, 1.0);
    const TipPose tip = sim.groundTruth().tip;
    const std::vector<double> curvature = segmentCurvatures(sim.backbone());
    std::cout << "friction " << friction << ": deepest " << deepest_m * 1e3 << " mm (reported " << deepest_reported_m * 1e3
              << " mm), tip y " << tip.p_BaseTip_Base.y() << " m, curvature at the base " << curvature.front()
              << " at the tip " << curvature.back() << " 1/m, " << sim.groundTruth().contacts.size() << " samples touching\n";
    EXPECT_LT(deepest_m, kPenetrationToleranceM);
    EXPECT_NEAR(deepest_reported_m, deepest_m, 1e-5);
    EXPECT_NEAR(tip.p_BaseTip_Base.y(), wall_y - radius, kPenetrationToleranceM);
    EXPECT_GT(curvature.back(), 2.0 * curvature.front());
    EXPECT_FALSE(sim.groundTruth().contacts.empty());
  }
  Scenario s = contactScenario(0.3);
  s.contact.enabled = false;
  s.scene.planes.push_back(wallAt(0.05));
  s.growth.initial_alpha = 1.0;
  Simulator sim(s);
  sim.setPressureSetpoints({Pressures(6.0, 0.0, 0.0), 13.8});
  sim.step(3.0);
  EXPECT_GT(sim.groundTruth().tip.p_BaseTip_Base.y(), 0.1);
}

// An unpressurised robot grown straight into a wall tilted 40 degrees across its path: the
// tip meets the wall and, as the tube lengthens, slides along it (new material at the tip has
// no anchor) while the body bends away, the tube's surface never more than the tolerance
// inside the wall.
TEST(Contact, ARobotGrownIntoATiltedWallBendsAlongIt) {
  for (double friction : {0.0, 0.3}) {
    Scenario s = contactScenario(friction);
    const double tilt = 40.0 * 3.14159265358979 / 180.0, radius = 0.5 * s.truth.backbone.diameter_m;
    PlaneSpec wall;
    wall.point_world_m = Eigen::Vector3d(0.0, 0.0, 0.20);
    wall.normal_world = Eigen::Vector3d(0.0, std::sin(tilt), -std::cos(tilt));
    s.scene.planes.push_back(wall);
    s.growth.initial_alpha = 0.3;
    Simulator sim(s);
    sim.setPressureSetpoints({Pressures::Zero(), 13.8});
    sim.setGrowthRate(0.1);
    const auto distance = [&](const Eigen::Vector3d& p) { return wall.normal_world.dot(p - wall.point_world_m); };
    double deepest_m = -1.0;
    std::optional<Eigen::Vector3d> first_touch;
    for (int k = 0; k < 70; ++k) {
      sim.step(0.1);
      for (const Eigen::Vector3d& p : densePoints(sim.backbone())) deepest_m = std::max(deepest_m, radius - distance(p));
      if (!first_touch && !sim.groundTruth().contacts.empty()) first_touch = sim.groundTruth().tip.p_BaseTip_Base;
    }
    ASSERT_TRUE(first_touch.has_value());
    const TipPose tip = sim.groundTruth().tip;
    const double slid_m = (tip.p_BaseTip_Base - *first_touch).norm();
    const double bend_deg = std::acos(std::clamp(tip.R_BaseTip(2, 2), -1.0, 1.0)) * 180.0 / 3.14159265358979;
    std::cout << "friction " << friction << ": deepest " << deepest_m * 1e3 << " mm, tip slid " << slid_m * 1e3
              << " mm along the wall, bent " << bend_deg << " deg, tip " << distance(tip.p_BaseTip_Base) * 1e3
              << " mm from the wall\n";
    EXPECT_LT(deepest_m, kPenetrationToleranceM);
    EXPECT_NEAR(distance(tip.p_BaseTip_Base), radius, kPenetrationToleranceM);  // on the wall
    EXPECT_GT(slid_m, 0.05);
    EXPECT_GT(bend_deg, 15.0);
  }
}

// A tunnel along the base axis from 10 to 30 cm, 3 cm inner radius (6 mm of play for the
// 48 mm tube). The robot starts with its tip inside the mouth, sPAM 1 pressurised (free, it
// bends 60 degrees), and grows to 42 cm: inside the tunnel the backbone stays within the
// play of the axis; beyond the exit it bends again.
TEST(Contact, ARobotGrownThroughATunnelFollowsItsAxisInsideIt) {
  Scenario s = contactScenario(0.3);
  TunnelSpec tunnel;
  tunnel.start_world_m = Eigen::Vector3d(0.0, 0.0, 0.10);
  tunnel.end_world_m = Eigen::Vector3d(0.0, 0.0, 0.30);
  tunnel.radius_m = 0.03;
  s.scene.tunnels.push_back(tunnel);
  s.growth.initial_alpha = 0.3;
  const double radius = 0.5 * s.truth.backbone.diameter_m, play = tunnel.radius_m - radius;
  Simulator sim(s);
  sim.setPressureSetpoints({Pressures(3.83, 0.0, 0.0), 13.8});
  sim.step(1.0);
  sim.setGrowthRate(0.1);
  double worst_offset_m = 0.0;
  for (int k = 0; k < 80; ++k) {
    sim.step(0.1);
    for (const Eigen::Vector3d& p : densePoints(sim.backbone())) {
      if (p.z() > 0.10 + radius && p.z() < 0.30 - radius) worst_offset_m = std::max(worst_offset_m, p.head<2>().norm());
    }
  }
  const Eigen::Vector3d tip = sim.groundTruth().tip.p_BaseTip_Base;
  std::cout << "tunnel: worst offset from the axis inside " << worst_offset_m * 1e3 << " mm (play " << play * 1e3
            << " mm), tip " << tip.transpose() << ", " << sim.groundTruth().contacts.size() << " samples touching\n";
  EXPECT_LT(worst_offset_m, play + kPenetrationToleranceM);
  EXPECT_GT(tip.z(), 0.33);        // out of the far end
  EXPECT_GT(tip.y(), play + 0.01);  // and bending again toward sPAM 1
}

// A robot sagging under gravity onto a floor 2 mm below its tube at the base, chambers at
// their set-points from t = 0, then held (no growth) for 5 s with a solve every 5 ms: the
// stored energy (elastic + gravity + contact springs) never rises, and the tip does not creep.
TEST(Contact, EnergyDoesNotGrowInARestingContact) {
  for (double friction : {0.0, 0.5}) {
    Scenario s = contactScenario(friction);
    s.effects.gravity = true;
    s.effects.tip_mass = true;
    s.base_pose.R_WorldBase = rotationFromRpyDeg(Eigen::Vector3d(-90, 0, -90));  // base z = world +x
    s.base_pose.p_WorldBase_World = Eigen::Vector3d(0.0, 0.0, 0.25);
    PlaneSpec floor;
    floor.point_world_m = Eigen::Vector3d(0.0, 0.0, 0.25 - 0.5 * s.truth.backbone.diameter_m - 0.002);
    s.scene.planes.push_back(floor);
    s.growth.initial_alpha = 1.0;
    s.initial_spam_pressures_kpa = Pressures(1.0, 0.5, 0.5);
    Simulator sim(s);
    sim.setPressureSetpoints({s.initial_spam_pressures_kpa, 13.8});
    sim.step(5e-3);
    ASSERT_FALSE(sim.groundTruth().contacts.empty());
    DiscreteBackbone& backbone = const_cast<DiscreteBackbone&>(sim.backbone());
    const Eigen::Vector3d tip_start = sim.groundTruth().tip.p_BaseTip_Base;
    double energy = backbone.storedEnergy(), worst_rise_j = 0.0;
    const double energy_start = energy;
    for (int k = 0; k < 1000; ++k) {
      sim.step(5e-3);
      const double e = backbone.storedEnergy();
      worst_rise_j = std::max(worst_rise_j, e - energy);
      energy = e;
    }
    const double creep_m = (sim.groundTruth().tip.p_BaseTip_Base - tip_start).norm();
    std::cout << "friction " << friction << ": energy " << energy_start << " -> " << energy << " J, worst rise "
              << worst_rise_j << " J, tip creep " << creep_m * 1e6 << " um, " << sim.groundTruth().contacts.size()
              << " samples touching\n";
    // Each solve stops at |dE/dx| <= 1e-8 N (or N m), so a solve's energy is known to about
    // |g| |dx| ~ 1e-11 J: a rise above 1e-10 J (2e-9 of the stored energy) would be real.
    EXPECT_LE(worst_rise_j, 1e-10);
    EXPECT_LE(energy, energy_start + 1e-10);
    EXPECT_LT(creep_m, 1e-6);
  }
}

// Tip eversion: a horizontal robot growing from 21 to 42 cm with its tube sagging onto a
// floor 0.5 mm below it: material at 15 cm of everted length, resting on the floor, stays where
// it was laid while the tube lengthens beyond it.
TEST(Contact, TubeLaidOnAFloorDoesNotSlideAsTheRobotGrows) {
  Scenario s = contactScenario(0.5);
  s.effects.gravity = true;
  s.effects.tip_mass = true;
  s.base_pose.R_WorldBase = rotationFromRpyDeg(Eigen::Vector3d(-90, 0, -90));  // base z = world +x
  s.base_pose.p_WorldBase_World = Eigen::Vector3d(0.0, 0.0, 0.25);
  PlaneSpec floor;
  const double floor_z = 0.25 - 0.5 * s.truth.backbone.diameter_m - 0.0005;
  floor.point_world_m = Eigen::Vector3d(0.0, 0.0, floor_z);
  s.scene.planes.push_back(floor);
  s.growth.initial_alpha = 0.5;
  Simulator sim(s);
  sim.step(0.5);
  const double l_eq = s.truth.backbone.equilibrium_length_m, sigma_m = 0.15;
  const auto worldOf = [&](const Eigen::Vector3d& p_Base) {
    return s.base_pose.p_WorldBase_World + s.base_pose.R_WorldBase * p_Base;
  };
  const Eigen::Vector3d laid = worldOf(materialPoint(sim.backbone(), sim.groundTruth().alpha, l_eq, sigma_m));
  sim.setGrowthRate(0.1);
  double worst_m = 0.0;
  for (int k = 0; k < 50; ++k) {
    sim.step(0.1);
    worst_m = std::max(worst_m, (worldOf(materialPoint(sim.backbone(), sim.groundTruth().alpha, l_eq, sigma_m)) - laid).norm());
  }
  std::cout << "material at " << sigma_m << " m laid at " << laid.transpose() << " (" << (laid.z() - floor_z) * 1e3
            << " mm above the floor), moved at most " << worst_m * 1e3 << " mm while growing to alpha "
            << sim.groundTruth().alpha << ", " << sim.groundTruth().contacts.size() << " samples touching\n";
  EXPECT_LT(laid.z() - floor_z, 0.5 * s.truth.backbone.diameter_m + kPenetrationToleranceM);  // it rests on the floor
  EXPECT_NEAR(sim.groundTruth().alpha, 1.0, 1e-9);
  EXPECT_LT(worst_m, 1e-3);
}

}  // namespace
}  // namespace vine::sim
