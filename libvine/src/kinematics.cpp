#include "vine/kinematics.hpp"

#include <cmath>
#include <string>

#include "vine/demand.hpp"
#include "vine/number_text.hpp"

namespace vine {
namespace {

Eigen::Matrix3d rotationFromFG(const Eigen::Vector3d& x, double f, double g, double t) {
  // [w]x with w = (-v, u, 0); [w]x^2 = w w^T - t I.
  const double u = x[1], v = x[2];
  Eigen::Matrix3d R;
  R << 1.0 - f * u * u, -f * u * v, g * u,  //
      -f * u * v, 1.0 - f * v * v, g * v,   //
      -g * u, -g * v, 1.0 - f * t;
  return R;
}

}  // namespace

BackboneGeometry<double> backboneGeometryOf(const BackboneParameters& b) {
  return {0.5 * b.diameter_m, b.equilibrium_length_m, b.axial_stiffness_n_per_m,
          b.bending_stiffness_nm_per_rad};
}

SpamGeometry<double> spamGeometryOf(const SpamParameters& s) {
  return {std::cos(s.angle_rad), std::sin(s.angle_rad), s.stiffness_per_kpa_n_per_m,
          s.equilibrium_length_m};
}

KinematicsModel::KinematicsModel(const RobotParameters& robot) : robot_(robot) {
  robot_.validate();
  backbone_ = backboneGeometryOf(robot_.backbone);
  for (int i = 0; i < kNumSpams; ++i) spams_[i] = spamGeometryOf(robot_.spams[i]);
}

void KinematicsModel::checkJoints(double alpha, const Pressures& p, LimitPolicy policy) const {
  const RobotLimits& lim = robot_.limits;
  const bool enforce = policy == LimitPolicy::kEnforce;
  if (!std::isfinite(alpha) || alpha <= 0.0 || (enforce && (alpha < lim.alpha_min ||
                                                             alpha > lim.alpha_max))) {
    throw InvalidInput("alpha: " + formatNumber(alpha) + " is outside [" +
                       formatNumber(lim.alpha_min) + ", " + formatNumber(lim.alpha_max) + "]" +
                       (enforce ? "" : " (extrapolation allows any alpha > 0)"));
  }
  for (int i = 0; i < kNumSpams; ++i) {
    if (!std::isfinite(p[i]) || p[i] < 0.0 || (enforce && p[i] > lim.max_pressure_kpa)) {
      throw InvalidInput("p" + std::to_string(i + 1) + "_kpa: " + formatNumber(p[i]) +
                         " is outside [0, " + formatNumber(lim.max_pressure_kpa) + "] kPa" +
                         (enforce ? "" : " (extrapolation allows any p >= 0, never negative)"));
    }
  }
}

Eigen::Vector3d KinematicsModel::arcCoordinates(double alpha, const Pressures& p) const {
  VINE_DEMAND(alpha > 0.0 && p[0] >= 0.0 && p[1] >= 0.0 && p[2] >= 0.0);
  return solveArcCoordinates(backbone_, spams_, alpha, p);
}

ArcParameters arcParametersFromCoordinates(
    const Eigen::Vector3d& x, const BackboneGeometry<double>& backbone,
    const std::array<SpamGeometry<double>, kNumSpams>& spams) {
  ArcParameters arc;
  arc.length_m = x[0];
  arc.theta_rad = std::hypot(x[1], x[2]);
  arc.phi_rad = arc.theta_rad > 0.0 ? std::atan2(x[2], x[1]) : 0.0;
  for (int i = 0; i < kNumSpams; ++i) {
    // Eq. 7: l_i = l - theta c cos(psi_i - phi) = l - c (u cos psi_i + v sin psi_i).
    arc.spam_lengths_m[i] =
        x[0] - backbone.half_diameter_m * (x[1] * spams[i].cos_psi + x[2] * spams[i].sin_psi);
  }
  return arc;
}

ArcParameters KinematicsModel::arcParameters(double alpha, const Pressures& p) const {
  return arcParametersFromCoordinates(arcCoordinates(alpha, p), backbone_, spams_);
}

Eigen::Matrix3d tipRotationFromArcCoordinates(const Eigen::Vector3d& x) {
  const double t = x[1] * x[1] + x[2] * x[2];
  double f, g, cos_theta;
  arcFunctionsFG(t, f, g, cos_theta);
  return rotationFromFG(x, f, g, t);
}

void KinematicsModel::forward(double alpha, const Pressures& p, TipPose& pose,
                              double& phi_rad) const {
  const Eigen::Vector3d x = arcCoordinates(alpha, p);
  const double t = x[1] * x[1] + x[2] * x[2];
  double f, g, cos_theta;
  arcFunctionsFG(t, f, g, cos_theta);
  pose.p_BaseTip_Base = Eigen::Vector3d(x[0] * f * x[1], x[0] * f * x[2], x[0] * g);
  pose.R_BaseTip = rotationFromFG(x, f, g, t);
  phi_rad = t > 0.0 ? std::atan2(x[2], x[1]) : 0.0;
}

TipPose KinematicsModel::tipPose(double alpha, const Pressures& p) const {
  TipPose pose;
  double phi_rad;
  forward(alpha, p, pose, phi_rad);
  return pose;
}

Eigen::Matrix<double, 3, 4> KinematicsModel::D_q_arcCoordinates(double alpha,
                                                                  const Pressures& p) const {
  VINE_DEMAND(alpha > 0.0 && p[0] >= 0.0 && p[1] >= 0.0 && p[2] >= 0.0);
  const ReducedSystem<double> sys = assembleReducedSystem(backbone_, spams_, p);
  const SymmetricAdjugate<double> adj = adjugateOf(sys);
  const Eigen::Vector3d x_unit = adj.solve(sys.b);  // x(1, p)
  Eigen::Matrix<double, 3, 4> D;
  D.col(0) = x_unit;  // x = alpha x(1, p)
  const double c = backbone_.half_diameter_m;
  for (int i = 0; i < kNumSpams; ++i) {
    const SpamGeometry<double>& s = spams_[i];
    const Eigen::Vector3d a_i(1.0, -c * s.cos_psi, -c * s.sin_psi);
    // Differentiate H x = b in p_i: H dx/dp_i = db/dp_i - dH/dp_i x = k_i a_i (l_i_eq - a_i.x).
    const double stretch_deficit = s.equilibrium_length_m - a_i.dot(x_unit);
    D.col(i + 1) = alpha * adj.solve(a_i * (s.stiffness_per_kpa_n_per_m * stretch_deficit));
  }
  return D;
}

Eigen::Matrix<double, 6, 3> D_x_tipTwist(const Eigen::Vector3d& x) {
  const double l = x[0], u = x[1], v = x[2];
  const ArcFunctions<double> a = arcFunctions(u * u + v * v);
  Eigen::Matrix<double, 6, 3> D;
  // p = l (f u, f v, g),  df/du = 2 u f_t, dg/du = 2 u g_t (and likewise in v).
  D.col(0) << a.f * u, a.f * v, a.g, 0.0, 0.0, 0.0;
  // w = J_l(r) r_dot with r = (-v, u, 0), J_l = I + f [r]x + h [r]x^2 (left Jacobian of SO(3)):
  // dw/du = J_l e_y = (-h u v, 1 - h v^2, -f v);  dw/dv = -J_l e_x = (-1 + h u^2, h u v, f u).
  D.col(1) << l * (a.f + 2.0 * u * u * a.f_t), l * 2.0 * u * v * a.f_t, l * 2.0 * u * a.g_t,
      -a.h * u * v, 1.0 - a.h * v * v, -a.f * v;
  D.col(2) << l * 2.0 * u * v * a.f_t, l * (a.f + 2.0 * v * v * a.f_t), l * 2.0 * v * a.g_t,
      -1.0 + a.h * u * u, a.h * u * v, a.f * u;
  return D;
}

PhysicalJacobian KinematicsModel::physicalJacobian(double alpha, const Pressures& p) const {
  const Eigen::Matrix<double, 3, 4> D_q_x = D_q_arcCoordinates(alpha, p);
  const Eigen::Vector3d x = alpha * D_q_x.col(0);
  return D_x_tipTwist(x) * D_q_x;
}

KinematicsModel::CurvatureCoefficients KinematicsModel::curvatureCoefficients(
    int spam_index) const {
  VINE_DEMAND(spam_index >= 0 && spam_index < kNumSpams);
  // With only sPAM i at pressure p (K_i = k_i p), in its own bending plane the system is
  // 2x2 in (l, w), w = theta:  [K_i + K, -c K_i; -c K_i, c^2 K_i + kappa] (l, w) =
  // (K_i l_i_eq + K l_eq, -c K_i l_i_eq); by Cramer's rule theta / l = w / l is
  //   c K (l_eq - l_i_eq) K_i / (kappa K l_eq + (c^2 K l_eq + kappa l_i_eq) K_i),
  // which is Eq. 52 with K_i = k_i p.
  const double c = backbone_.half_diameter_m, K = backbone_.axial_stiffness_n_per_m;
  const double kappa = backbone_.bending_stiffness_nm_per_rad;
  const double l_eq = backbone_.equilibrium_length_m;
  const SpamGeometry<double>& s = spams_[spam_index];
  const double denominator = kappa * K * l_eq;
  return {c * K * (l_eq - s.equilibrium_length_m) * s.stiffness_per_kpa_n_per_m / denominator,
          (c * c * K * l_eq + kappa * s.equilibrium_length_m) * s.stiffness_per_kpa_n_per_m /
              denominator};
}

}  // namespace vine
