#include "vine/sim/contact.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "vine/config_error.hpp"
#include "vine/demand.hpp"

namespace vine::sim {
namespace {

[[noreturn]] void fail(const std::string& key, const std::string& message) {
  throw ConfigError("contact." + key, message);
}

/// A unit vector perpendicular to a (unit) axis.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d other = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return axis.cross(other).normalized();
}

}  // namespace

void ContactOptions::validate() const {
  if (!(std::isfinite(stiffness_n_per_m) && stiffness_n_per_m > 0.0)) fail("stiffness_n_per_m", "must be finite and > 0");
  if (!(std::isfinite(friction) && friction >= 0.0)) fail("friction", "must be finite and >= 0");
  if (!(std::isfinite(slip_m) && slip_m > 0.0 && slip_m <= 0.01)) fail("slip_m", "must be in (0, 0.01] m");
  if (!(std::isfinite(tunnel_wall_m) && tunnel_wall_m > 0.0)) fail("tunnel_wall_m", "must be finite and > 0");
  if (samples_per_segment < 1 || samples_per_segment > 8) fail("samples_per_segment", "must be in 1..8");
}

BackboneContact::BackboneContact(const ContactOptions& options, const SceneSpec& scene, const BasePose& base,
                                 double tube_radius_m, int segments)
    : options_(options), radius_m_(tube_radius_m), segments_(segments) {
  options_.validate();
  VINE_DEMAND(tube_radius_m > 0.0 && segments >= 1);
  const Eigen::Matrix3d R_BaseWorld = base.R_WorldBase.transpose();
  const auto toBase = [&](const Eigen::Vector3d& p_World) -> Eigen::Vector3d {
    return R_BaseWorld * (p_World - base.p_WorldBase_World);
  };
  for (const PlaneSpec& p : scene.planes) {
    Plane plane;
    plane.point = toBase(p.point_world_m);
    plane.normal = R_BaseWorld * p.normal_world.normalized();
    // The rectangle's axes as the renderer takes them: axis_world made perpendicular to n.
    const Eigen::Vector3d n_World = p.normal_world.normalized();
    const Eigen::Vector3d u_World = (p.axis_world - p.axis_world.dot(n_World) * n_World).normalized();
    plane.axis_u = R_BaseWorld * u_World;
    plane.axis_v = R_BaseWorld * n_World.cross(u_World);
    plane.half_size = p.half_size_m;
    planes_.push_back(plane);
  }
  for (const BoxSpec& b : scene.boxes) boxes_.push_back({toBase(b.center_world_m), R_BaseWorld * b.R_WorldBox, b.half_size_m});
  for (const TunnelSpec& t : scene.tunnels) {
    const Eigen::Vector3d start = toBase(t.start_world_m), end = toBase(t.end_world_m);
    tunnels_.push_back({start, (end - start).normalized(), (end - start).norm(), t.radius_m + 0.5 * options_.tunnel_wall_m});
  }
  const int per = options_.samples_per_segment;
  for (int j = 0; j < segments; ++j) {
    for (int m = 1; m <= per; ++m) samples_.push_back({j, static_cast<double>(m) / per});
  }
  state_.assign(samples_.size(), Lagged{});
  remap_work_ = state_;
  contacts_.reserve(samples_.size());
}

void BackboneContact::addObstacle(double distance, const Eigen::Vector3d& normal, double reach, double& energy,
                                  Eigen::Vector3d* force, Eigen::Matrix3d* stiffness, double* deepest_m) const {
  const double depth = reach - distance;
  if (depth <= 0.0) return;
  const double k = options_.stiffness_n_per_m;
  energy += 0.5 * k * depth * depth;
  if (force) *force += k * depth * normal;
  if (stiffness) *stiffness += k * normal * normal.transpose();
  if (deepest_m) *deepest_m = std::max(*deepest_m, depth);
}

double BackboneContact::penalty(const Eigen::Vector3d& q, Eigen::Vector3d* force, Eigen::Matrix3d* stiffness,
                                double* deepest_m) const {
  double energy = 0.0;
  const double r = radius_m_;
  for (const Plane& p : planes_) {
    const Eigen::Vector3d w = q - p.point;
    const double distance = p.normal.dot(w);
    if (distance < -r) continue;  // deeper than the tube is wide: the other side of the plane
    if (std::abs(p.axis_u.dot(w)) > p.half_size[0] || std::abs(p.axis_v.dot(w)) > p.half_size[1]) continue;
    addObstacle(distance, p.normal, r, energy, force, stiffness, deepest_m);
  }
  for (const Box& b : boxes_) {
    const Eigen::Vector3d local = b.R_BaseBox.transpose() * (q - b.center);
    const Eigen::Vector3d excess = local.cwiseAbs() - b.half_size;
    const Eigen::Vector3d outside = excess.cwiseMax(0.0);
    const double outside_m = outside.norm();
    Eigen::Vector3d normal_Box;
    double distance;
    if (outside_m > 0.0) {
      if (outside_m >= r) continue;
      distance = outside_m;
      normal_Box = outside.cwiseProduct(local.cwiseSign()) / outside_m;
    } else {  // inside: out through the nearest face
      int face = 0;
      distance = excess.maxCoeff(&face);
      normal_Box = Eigen::Vector3d::Unit(face) * (local[face] < 0.0 ? -1.0 : 1.0);
    }
    addObstacle(distance, b.R_BaseBox * normal_Box, r, energy, force, stiffness, deepest_m);
  }
  const double reach = r + 0.5 * options_.tunnel_wall_m;
  for (const Tunnel& t : tunnels_) {
    const Eigen::Vector3d w = q - t.start;
    const double along = t.axis.dot(w);
    if (along < -reach || along > t.length + reach) continue;
    const Eigen::Vector3d radial = w - along * t.axis;
    const double rho = radial.norm();
    const Eigen::Vector3d e_radial = rho > 1e-12 ? Eigen::Vector3d(radial / rho) : perpendicular(t.axis);
    const double overshoot = along < 0.0 ? along : (along > t.length ? along - t.length : 0.0);
    // From the nearest point of the wall's mid-surface (or of a rim) to q.
    const Eigen::Vector3d offset = (rho - t.mid_radius) * e_radial + overshoot * t.axis;
    const double distance = offset.norm();
    if (distance >= reach) continue;
    const Eigen::Vector3d normal = distance > 1e-12 ? Eigen::Vector3d(offset / distance) : e_radial;
    addObstacle(distance, normal, reach, energy, force, stiffness, deepest_m);
  }
  return energy;
}

Eigen::Vector3d BackboneContact::frictionForce(const Lagged& state, const Eigen::Vector3d& q, bool* slipping) const {
  const Eigen::Vector3d& n = state.normal_Base;
  Eigen::Vector3d u = q - state.anchor_Base;
  u -= n.dot(u) * n;
  const double slip = u.norm(), limit = options_.friction * state.normal_force_n;
  if (slipping) *slipping = slip > options_.slip_m;
  return slip <= options_.slip_m ? Eigen::Vector3d(-limit / options_.slip_m * u) : Eigen::Vector3d(-limit / slip * u);
}

double BackboneContact::sampleEnergy(int s, const Eigen::Vector3d& q, Eigen::Vector3d* force,
                                     Eigen::Matrix3d* stiffness) const {
  if (force) force->setZero();
  if (stiffness) stiffness->setZero();
  double energy = penalty(q, force, stiffness);
  const Lagged& state = state_[s];
  if (!state.anchored || state.normal_force_n <= 0.0 || options_.friction <= 0.0) return energy;
  // Friction: mu lambda f(|u|) (see the header).
  const Eigen::Vector3d& n = state.normal_Base;
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
  const Eigen::Vector3d u = P * (q - state.anchor_Base);
  const double slip = u.norm(), limit = options_.friction * state.normal_force_n, eps = options_.slip_m;
  if (slip <= eps) {
    energy += limit * slip * slip / (2.0 * eps);
    if (force) *force -= limit / eps * u;
    if (stiffness) *stiffness += limit / eps * P;
  } else {
    const Eigen::Vector3d direction = u / slip;
    energy += limit * (slip - 0.5 * eps);
    if (force) *force -= limit * direction;
    if (stiffness) *stiffness += limit / slip * (P - direction * direction.transpose());
  }
  return energy;
}

double BackboneContact::samplePenaltyEnergy(int, const Eigen::Vector3d& q) const { return penalty(q, nullptr, nullptr); }

bool BackboneContact::update(const std::vector<Eigen::Vector3d>& q, double alpha, double equilibrium_length_m) {
  VINE_DEMAND(q.size() == samples_.size());
  bool new_contact = false;
  state_changed_ = false;
  contacts_.clear();
  for (std::size_t s = 0; s < samples_.size(); ++s) {
    Lagged& state = state_[s];
    Eigen::Vector3d normal_force = Eigen::Vector3d::Zero();
    double deepest_m = 0.0;
    penalty(q[s], &normal_force, nullptr, &deepest_m);
    const double lambda = normal_force.norm();
    if (lambda > 0.0) {
      ContactPoint c;
      c.sample = static_cast<int>(s);
      c.arc_length_m = (samples_[s].segment + samples_[s].fraction) / segments_ * alpha * equilibrium_length_m;
      const Eigen::Vector3d n = normal_force / lambda;
      c.p_BaseContact_Base = q[s] - radius_m_ * n;
      c.normal_force_Base_n = normal_force;
      c.penetration_m = deepest_m;
      if (state.anchored && state.normal_force_n > 0.0) c.friction_force_Base_n = frictionForce(state, q[s], &c.slipping);
      contacts_.push_back(c);
    }
    if (lambda <= 0.0) {  // out of contact: no anchor
      state_changed_ |= state.anchored;
      state.anchored = false;
      state.normal_force_n = 0.0;
    } else {
      const Eigen::Vector3d n = normal_force / lambda;
      if (!state.anchored) {  // it touched coming from where it was: stuck there
        state.anchored = true;
        state.anchor_Base = state.last_q_Base;
        new_contact = true;
      }
      // Slipping: the anchor follows to eps behind the sample, along the slip.
      Eigen::Vector3d u = q[s] - state.anchor_Base;
      u -= n.dot(u) * n;
      if (u.norm() > options_.slip_m) state.anchor_Base = q[s] - options_.slip_m / u.norm() * u;
      state_changed_ |= std::abs(lambda - state.normal_force_n) > 1e-12 * (1.0 + lambda) ||
                        (n - state.normal_Base).cwiseAbs().maxCoeff() > 1e-12;
      state.normal_force_n = lambda;
      state.normal_Base = n;
    }
    state_changed_ |= (q[s] - state.last_q_Base).cwiseAbs().maxCoeff() > 1e-12 && state.anchored;
    state.last_q_Base = q[s];
  }
  state_changed_ |= new_contact;
  return new_contact;
}

void BackboneContact::followGrowth(double alpha_old, double alpha_new) {
  VINE_DEMAND(alpha_old > 0.0 && alpha_new > 0.0);
  // Sample s holds normalised coordinate c_s = (s + 1) / M (M samples, evenly spaced); the
  // material now under it held c_s alpha_new / alpha_old before. c = 0 is the fixed base.
  const int count = static_cast<int>(samples_.size());
  for (int s = 0; s < count; ++s) {
    const double position = (s + 1.0) * alpha_new / alpha_old - 1.0;  // in old sample indices
    Lagged& out = remap_work_[s];
    out = Lagged{};
    if (position > count - 1.0 + 1e-12) continue;  // new material, beyond the old tip
    const int lo = std::min(static_cast<int>(std::floor(position)), count - 2);
    const double w = position - lo;
    const Lagged base{};  // the base: at the origin, never in contact
    const Lagged& a = lo >= 0 ? state_[lo] : base;
    const Lagged& b = state_[std::min(lo + 1, count - 1)];
    out.last_q_Base = (1.0 - w) * a.last_q_Base + w * b.last_q_Base;
    if (!(a.anchored && b.anchored)) {  // at an edge of contact: the anchored neighbour's slip
      if (!a.anchored && !b.anchored) continue;
      const Lagged& held = a.anchored ? a : b;
      const Eigen::Vector3d last_q_Base = out.last_q_Base;
      out = held;
      out.anchor_Base += last_q_Base - held.last_q_Base;
      out.last_q_Base = last_q_Base;
      continue;
    }
    out.anchored = true;
    out.anchor_Base = (1.0 - w) * a.anchor_Base + w * b.anchor_Base;
    out.normal_force_n = (1.0 - w) * a.normal_force_n + w * b.normal_force_n;
    out.normal_Base = ((1.0 - w) * a.normal_Base + w * b.normal_Base).normalized();
  }
  state_.swap(remap_work_);
  state_changed_ = true;
}

}  // namespace vine::sim
