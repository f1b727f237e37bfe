#pragma once
// Forward kinematics and the physical Jacobian of the growing, steering robot
// (paper Sec. III-B to III-D) on the reduction of reduced_equilibrium.hpp.
//
// Joint vector q = (alpha, p1_kpa, p2_kpa, p3_kpa). Arc coordinates x = (l, u, v) with
// u = theta cos phi, v = theta sin phi: smooth through the straight configuration, where
// phi is undefined (reported as 0 there).
#include <Eigen/Core>
#include <array>

#include "vine/reduced_equilibrium.hpp"
#include "vine/robot_parameters.hpp"

namespace vine {

using Pressures = Eigen::Vector3d;  // sPAM pressures p1..p3 [kPa]

/// Arc-space parameters of Sec. III-B (Eqs. 5-7).
struct ArcParameters {
  double phi_rad = 0.0;     // bending-plane angle about base +z (0 when straight)
  double theta_rad = 0.0;   // total bending angle, >= 0
  double length_m = 0.0;    // backbone arc length l
  std::array<double, kNumSpams> spam_lengths_m{};  // l_i (Eq. 7)
};

/// The tip frame in the base frame: p_BaseTip_Base and R_BaseTip (DESIGN.md section 2).
struct TipPose {
  Eigen::Vector3d p_BaseTip_Base = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_BaseTip = Eigen::Matrix3d::Identity();
};

/// Tip twist rates per unit rate of q = (alpha, p1, p2, p3): rows 0-2 the tip point's
/// velocity, rows 3-5 the angular velocity w with dR_BaseTip/dt = [w]x R_BaseTip, both in
/// the base frame (Eq. 27).
using PhysicalJacobian = Eigen::Matrix<double, 6, 4>;

/// Where joint values are checked against the robot's limits.
enum class LimitPolicy {
  kEnforce,              // alpha in [alpha_min, alpha_max], p_i in [0, max_pressure_kpa]
  kAllowUpperExtrapolation  // alpha > 0 and p_i >= 0 only: beyond the upper limits allowed
};

class KinematicsModel {
 public:
  /// Validates `robot` (throws vine::InvalidInput naming the key) and precomputes constants.
  explicit KinematicsModel(const RobotParameters& robot);

  const RobotParameters& robot() const { return robot_; }

  /// Throws vine::InvalidInput if alpha or a pressure is non-finite or outside the policy.
  void checkJoints(double alpha, const Pressures& pressures_kpa, LimitPolicy policy) const;

  /// x = (l, u, v) [m, rad, rad]. Requires alpha > 0 and p_i >= 0 (VINE_DEMAND).
  Eigen::Vector3d arcCoordinates(double alpha, const Pressures& pressures_kpa) const;

  ArcParameters arcParameters(double alpha, const Pressures& pressures_kpa) const;

  TipPose tipPose(double alpha, const Pressures& pressures_kpa) const;

  /// Position, rotation and phi in one pass (the 30 Hz / 500 Hz hot path).
  void forward(double alpha, const Pressures& pressures_kpa, TipPose& pose,
               double& phi_rad) const;

  /// D_q_arcCoordinates: 3x4, by the implicit function theorem on H x = b (Eq. 31):
  /// d x / d alpha = x(1, p);  d x / d p_i = alpha H^-1 k_i a_i (l_i_eq - a_i . x(1, p)).
  Eigen::Matrix<double, 3, 4> D_q_arcCoordinates(double alpha, const Pressures& p) const;

  /// D_q_tipTwist = D_x_tipTwist(x) * D_q_arcCoordinates (Eqs. 28-31), analytic.
  PhysicalJacobian physicalJacobian(double alpha, const Pressures& pressures_kpa) const;

  /// Eq. 52: backbone curvature theta / l [1/m] with only sPAM `spam_index` pressurised is
  /// exactly k1 p / (k2 p + 1); k1 in 1/(m kPa), k2 in 1/kPa. Independent of alpha.
  struct CurvatureCoefficients {
    double k1_per_m_kpa;
    double k2_per_kpa;
    double curvatureAt(double pressure_kpa) const {
      return k1_per_m_kpa * pressure_kpa / (k2_per_kpa * pressure_kpa + 1.0);
    }
  };
  CurvatureCoefficients curvatureCoefficients(int spam_index) const;

  const BackboneGeometry<double>& backboneGeometry() const { return backbone_; }
  const std::array<SpamGeometry<double>, kNumSpams>& spamGeometry() const { return spams_; }

 private:
  RobotParameters robot_;
  BackboneGeometry<double> backbone_;
  std::array<SpamGeometry<double>, kNumSpams> spams_;
};

/// Geometry of the reduced system from robot parameters (also used by calibration).
BackboneGeometry<double> backboneGeometryOf(const BackboneParameters& backbone);
SpamGeometry<double> spamGeometryOf(const SpamParameters& spam);

/// phi, theta, l and the sPAM lengths (Eq. 7) from x = (l, u, v).
ArcParameters arcParametersFromCoordinates(const Eigen::Vector3d& x,
                                           const BackboneGeometry<double>& backbone,
                                           const std::array<SpamGeometry<double>, kNumSpams>& spams);

/// R_BaseTip: rotation by theta about (-sin phi, cos phi, 0), i.e. by the rotation vector
/// w = (-v, u, 0): R = I + g [w]x + f [w]x^2 (Rodrigues with smooth f, g).
Eigen::Matrix3d tipRotationFromArcCoordinates(const Eigen::Vector3d& x);

/// D_x_tipTwist: 6x3 derivative of (tip velocity, angular velocity) per unit rate of x.
Eigen::Matrix<double, 6, 3> D_x_tipTwist(const Eigen::Vector3d& x);

}  // namespace vine
