#pragma once
// Contact of the discretised backbone with the scene: planes, boxes and tunnels
// push on the tube (its diameter, not its centre line), with Coulomb friction, and growth
// adds material at the tip (tip eversion) so the body laid along an obstacle stays there.
//
// Method: penalty terms in the potential that DiscreteBackbone minimises. The backbone is
// quasi-static (its shape is the minimiser of its potential, solved at 200 Hz inside the
// 1 kHz tick; no mass, no velocity), so there is no explicit time step whose stability a
// stiff spring could break: a penalty k d^2 / 2 is one more smooth convex term for the same
// warm-started Newton, with an exact normal Hessian block k n n^T (Gauss-Newton in the
// sample's position). Projected constraints would need an active-set QP inside every Newton
// step for the same result within d = F / k (below 0.02 mm at the default k).
//
// Samples. Contact is felt by spheres of the tube's radius r at samples_per_segment points
// per segment: at fraction t = m / S (m = 1..S) of segment j's arc, so t = 1 is node j + 1.
// Sample s = j S + m - 1 sits at material coordinate sigma_s = (j + t) / N * alpha l_eq
// (arc length of everted tube from the base).
//
// Obstacles, in Base (the scene is given in World and moved through base_pose):
//   plane  - a one-sided half-space behind the plane (within half_size_m when finite);
//            points deeper than the tube's diameter are on the other side (no contact);
//   box    - the signed distance to an oriented box;
//   tunnel - a wall of thickness w from radius R (inner radius, radius_m) to R + w around the
//            axis from start to end: the distance to its mid-surface (a finite cylinder of
//            radius R + w / 2, with its two rims) against r + w / 2, from inside or outside.
// Each gives a penetration d = reach - distance > 0 and the outward normal n (toward the
// sample): energy k d^2 / 2, force k d n on the sample.
//
// Friction (regularised Coulomb with lagged normal force, as in incremental contact
// mechanics): each sample in contact keeps an anchor a (where it stuck) and the normal force
// lambda and normal n of the last solve. Within a solve, its tangential slip u = P (q - a),
// P = I - n n^T, costs mu lambda f(|u|), f(x) = x^2 / (2 eps) for x <= eps and x - eps / 2
// beyond (eps = slip_m): a spring while sticking, a force of exactly mu lambda while
// slipping. After the solve the anchor follows a slipping sample to eps behind it, lambda
// and n are refreshed, and a sample that left contact loses its anchor.
//
// Tip eversion. As alpha grows the N segments stretch, so sample s moves to new material
// (sigma_s grows). The material already everted does not move, so each sample takes the
// anchor (and lambda, n) of the material now under it, interpolated between the samples
// that held that material before; material beyond the old tip is new and has no anchor.
// With friction, the tube laid along an obstacle stays where it was laid while it lengthens.
#include <Eigen/Core>
#include <vector>

#include "vine/sim/contact_options.hpp"
#include "vine/sim/scenario.hpp"

namespace vine::sim {

/// One sample in contact, after a solve (ground truth).
struct ContactPoint {
  int sample = 0;                  // index s (see above)
  double arc_length_m = 0.0;       // sigma_s: material coordinate from the base
  Eigen::Vector3d p_BaseContact_Base = Eigen::Vector3d::Zero();  // on the tube's surface
  Eigen::Vector3d normal_force_Base_n = Eigen::Vector3d::Zero();   // on the tube, from the scene
  Eigen::Vector3d friction_force_Base_n = Eigen::Vector3d::Zero();
  double penetration_m = 0.0;      // deepest over the obstacles it touches
  bool slipping = false;
};

class BackboneContact {
 public:
  /// Obstacles from the scene, moved into Base; r = half the tube's diameter.
  BackboneContact(const ContactOptions& options, const SceneSpec& scene, const BasePose& base_pose,
                  double tube_radius_m, int segments);

  int sampleCount() const { return static_cast<int>(samples_.size()); }
  int sampleSegment(int s) const { return samples_[s].segment; }
  double sampleFraction(int s) const { return samples_[s].fraction; }

  /// Energy of sample s at q_Base (penalty + friction with the lagged state); force = -dE/dq
  /// on the sample, stiffness = its Gauss-Newton d2E/dq2 (positive semi-definite). Either
  /// output may be null. Returns 0 (and zeroes) far from every obstacle.
  double sampleEnergy(int s, const Eigen::Vector3d& q_Base, Eigen::Vector3d* force_Base,
                      Eigen::Matrix3d* stiffness_Base) const;
  /// The penalty part only (the stored elastic energy of the contact springs).
  double samplePenaltyEnergy(int s, const Eigen::Vector3d& q_Base) const;

  /// After a solve, at the solved sample positions: the lagged normal forces, normals and
  /// anchors for the next solve, and the ground truth. Returns true if a sample came into
  /// contact (its friction starts in the next solve: the caller may solve again at once).
  bool update(const std::vector<Eigen::Vector3d>& q_Base, double alpha, double equilibrium_length_m);
  /// True when the last update changed the lagged state (a repeated solve could move).
  bool stateChanged() const { return state_changed_; }
  /// Tip eversion: the state follows the material from alpha_old to alpha_new.
  void followGrowth(double alpha_old, double alpha_new);

  const std::vector<ContactPoint>& contacts() const { return contacts_; }

 private:
  struct Sample {
    int segment = 0;
    double fraction = 1.0;
  };
  struct Lagged {  // friction state of one sample
    bool anchored = false;
    Eigen::Vector3d anchor_Base = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal_Base = Eigen::Vector3d::Zero();
    double normal_force_n = 0.0;
    Eigen::Vector3d last_q_Base = Eigen::Vector3d::Zero();  // where it was after the last solve
  };
  struct Plane {
    Eigen::Vector3d point, normal, axis_u, axis_v;
    Eigen::Vector2d half_size;
  };
  struct Box {
    Eigen::Vector3d center;
    Eigen::Matrix3d R_BaseBox;
    Eigen::Vector3d half_size;
  };
  struct Tunnel {
    Eigen::Vector3d start, axis;
    double length = 0.0, mid_radius = 0.0;
  };

  /// Sum over obstacles at q: penalty energy, force k d n and stiffness k n n^T; deepest d.
  double penalty(const Eigen::Vector3d& q, Eigen::Vector3d* force, Eigen::Matrix3d* stiffness,
                 double* deepest_m = nullptr) const;
  void addObstacle(double distance, const Eigen::Vector3d& normal, double reach, double& energy,
                   Eigen::Vector3d* force, Eigen::Matrix3d* stiffness, double* deepest_m) const;
  /// Friction force on sample s at q with its lagged state (and whether it slips).
  Eigen::Vector3d frictionForce(const Lagged& state, const Eigen::Vector3d& q, bool* slipping) const;

  ContactOptions options_;
  double radius_m_;
  int segments_;
  std::vector<Sample> samples_;
  std::vector<Plane> planes_;
  std::vector<Box> boxes_;
  std::vector<Tunnel> tunnels_;
  std::vector<Lagged> state_, remap_work_;
  std::vector<ContactPoint> contacts_;
  bool state_changed_ = false;
};

}  // namespace vine::sim
