#pragma once
// The static equilibrium of Sec. III-B/C as one 3x3 symmetric positive-definite solve.
//
// Derivation (DESIGN.md section 2). Write x = (l, u, v) with u = theta cos phi,
// v = theta sin phi and c = D_tube / 2. Eq. 7 makes every sPAM length linear in x:
//
//     l_i = l - theta c cos(psi_i - phi) = a_i . x,   a_i = (1, -c cos psi_i, -c sin psi_i).
//
// With T_i = K_i (l_i - l_i_eq), K_i = k_i p_i (Eqs. 2, 3), the potential
//
//     E(x) = 1/2 sum_i K_i (a_i . x - l_i_eq)^2 + 1/2 K (l - l_eq)^2 + 1/2 kappa (u^2 + v^2)
//
// has gradient
//
//     dE/dl       = sum_i T_i + K (l - l_eq)                        (= 0 is Eq. 13)
//     dE/d(u, v)  = -c sum_i T_i (cos psi_i, sin psi_i) + kappa (u, v)  (= 0 is Eq. 14)
//
// so equilibrium is grad E = 0, i.e. H x = b with
//
//     H = sum_i K_i a_i a_i^T + diag(K, kappa, kappa),   b = sum_i K_i l_i_eq a_i + K l_eq e_1.
//
// H is symmetric positive definite whenever K, kappa > 0 and every p_i >= 0, so the
// solution is unique. Growth (Eqs. 21-23) divides every stiffness by alpha and multiplies
// every equilibrium length by alpha: H -> H / alpha and b -> b, hence
//
//     x(alpha, p) = alpha x(1, p)                                       (Eqs. 25, 26)
//
// which is the paper's growth invariance (phi and theta / l unchanged) in closed form.
// Everything here is templated on the scalar so that Ceres Jets pass through unchanged.
#include <Eigen/Core>
#include <array>

#include "vine/arc_functions.hpp"

namespace vine {

/// Per-sPAM constants of the reduced system: the direction cosines of psi_i and its spring.
template <typename T>
struct SpamGeometry {
  T cos_psi;
  T sin_psi;
  T stiffness_per_kpa_n_per_m;  // k_i
  T equilibrium_length_m;       // l_i_eq at alpha = 1
};

/// Backbone constants of the reduced system, at alpha = 1.
template <typename T>
struct BackboneGeometry {
  T half_diameter_m;               // c
  T equilibrium_length_m;          // l_eq
  T axial_stiffness_n_per_m;       // K
  T bending_stiffness_nm_per_rad;  // kappa
};

/// The symmetric 3x3 system H x = b at alpha = 1, stored as its six distinct entries.
template <typename T>
struct ReducedSystem {
  T h00, h01, h02, h11, h12, h22;
  Eigen::Matrix<T, 3, 1> b;
};

/// The adjugate of a symmetric 3x3 matrix (six distinct entries) and its determinant.
template <typename T>
struct SymmetricAdjugate {
  T c00, c01, c02, c11, c12, c22;
  T determinant;

  Eigen::Matrix<T, 3, 1> solve(const Eigen::Matrix<T, 3, 1>& rhs) const {
    const T inv_det = T(1.0) / determinant;
    return Eigen::Matrix<T, 3, 1>((c00 * rhs[0] + c01 * rhs[1] + c02 * rhs[2]) * inv_det,
                                  (c01 * rhs[0] + c11 * rhs[1] + c12 * rhs[2]) * inv_det,
                                  (c02 * rhs[0] + c12 * rhs[1] + c22 * rhs[2]) * inv_det);
  }
};

/// Assembles H and b (derivation above) for sPAM pressures p_i >= 0 in kPa.
template <typename T, typename P>
ReducedSystem<T> assembleReducedSystem(const BackboneGeometry<T>& backbone,
                                       const std::array<SpamGeometry<T>, 3>& spams,
                                       const P& pressures_kpa) {
  const T& c = backbone.half_diameter_m;
  T sum_k = T(0.0), sum_k_cos = T(0.0), sum_k_sin = T(0.0);
  T sum_k_cos2 = T(0.0), sum_k_cos_sin = T(0.0), sum_k_sin2 = T(0.0);
  T sum_kl = T(0.0), sum_kl_cos = T(0.0), sum_kl_sin = T(0.0);
  for (int i = 0; i < 3; ++i) {
    const SpamGeometry<T>& s = spams[i];
    const T stiffness = s.stiffness_per_kpa_n_per_m * pressures_kpa[i];  // K_i (Eq. 3)
    const T k_cos = stiffness * s.cos_psi;
    const T k_sin = stiffness * s.sin_psi;
    sum_k += stiffness;
    sum_k_cos += k_cos;
    sum_k_sin += k_sin;
    sum_k_cos2 += k_cos * s.cos_psi;
    sum_k_cos_sin += k_cos * s.sin_psi;
    sum_k_sin2 += k_sin * s.sin_psi;
    sum_kl += stiffness * s.equilibrium_length_m;
    sum_kl_cos += k_cos * s.equilibrium_length_m;
    sum_kl_sin += k_sin * s.equilibrium_length_m;
  }
  const T& K = backbone.axial_stiffness_n_per_m;
  const T& kappa = backbone.bending_stiffness_nm_per_rad;
  ReducedSystem<T> sys;
  sys.h00 = sum_k + K;
  sys.h01 = -c * sum_k_cos;
  sys.h02 = -c * sum_k_sin;
  sys.h11 = c * c * sum_k_cos2 + kappa;
  sys.h12 = c * c * sum_k_cos_sin;
  sys.h22 = c * c * sum_k_sin2 + kappa;
  sys.b = Eigen::Matrix<T, 3, 1>(sum_kl + K * backbone.equilibrium_length_m, -c * sum_kl_cos,
                                 -c * sum_kl_sin);
  return sys;
}

/// Cofactors of H; H^-1 = adjugate / determinant (cheaper than a factorisation at 3x3).
template <typename T>
SymmetricAdjugate<T> adjugateOf(const ReducedSystem<T>& s) {
  SymmetricAdjugate<T> a;
  a.c00 = s.h11 * s.h22 - s.h12 * s.h12;
  a.c01 = s.h02 * s.h12 - s.h01 * s.h22;
  a.c02 = s.h01 * s.h12 - s.h02 * s.h11;
  a.c11 = s.h00 * s.h22 - s.h02 * s.h02;
  a.c12 = s.h01 * s.h02 - s.h00 * s.h12;
  a.c22 = s.h00 * s.h11 - s.h01 * s.h01;
  a.determinant = s.h00 * a.c00 + s.h01 * a.c01 + s.h02 * a.c02;
  return a;
}

/// x = (l, u, v) at the given growth alpha: alpha * H^-1 b (Eqs. 13, 14, 21-26).
template <typename T, typename P>
Eigen::Matrix<T, 3, 1> solveArcCoordinates(const BackboneGeometry<T>& backbone,
                                           const std::array<SpamGeometry<T>, 3>& spams,
                                           const T& alpha, const P& pressures_kpa) {
  const ReducedSystem<T> sys = assembleReducedSystem(backbone, spams, pressures_kpa);
  return alpha * adjugateOf(sys).solve(sys.b);
}

/// Tip position (l/theta) [(1 - cos theta) cos phi, (1 - cos theta) sin phi, sin theta]
/// written smoothly in x: p = l (f u, f v, g) with f, g from arc_functions.hpp.
template <typename T>
Eigen::Matrix<T, 3, 1> tipPositionFromArcCoordinates(const Eigen::Matrix<T, 3, 1>& x) {
  const T t = x[1] * x[1] + x[2] * x[2];
  T f, g, cos_theta;
  arcFunctionsFG(t, f, g, cos_theta);
  return Eigen::Matrix<T, 3, 1>(x[0] * f * x[1], x[0] * f * x[2], x[0] * g);
}

}  // namespace vine
