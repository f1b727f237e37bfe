#pragma once
// The constrained pressure-rate solve of Eq. 44, on the step (DESIGN.md section 3):
//
//     q_dot = argmin |J_s q_dot - e|^2   subject to   lower <= q_dot <= upper,
//     lower_i = max(-p_k,i / dt, -r),   upper_i = min((p_max - p_k,i) / dt, r),
//
// with p_k the last commanded set-point, dt the control period and r an optional rate limit,
// so that the next set-point p_k + dt q_dot lies in [0, p_max]. (The paper's bound
// 0 <= q <= p_max is on the pressures, not on their rates; we bound the step.)
//
// Three sPAMs for two feature coordinates: J_s (2x3, rank 2) has a null direction n, the
// co-contraction that bends nothing, so the minimisers form a segment {x1 + t n} in the box.
// All minimisers share the same fitted value J_s x (the cost is strictly convex in J_s x),
// hence the minimiser set is exactly {x in box : J_s x = J_s x1}. We take the one nearest
// to a preferred point; with preferred = -p_k / dt that is the least next set-point
// |p_k + dt q_dot|, i.e. the least co-contraction (least pressure, least air). How:
//
//  1. Stark-Parker BVLS finds one minimiser x1 (active set on the bounds; on the free set
//     the subproblem is solved by the minimum-distance correction z = x + A_F^+ (b - A x),
//     A_F = A with bound columns zeroed, for any free-set size and rank). In floating point:
//     A_F^+ comes from a complete orthogonal decomposition (pivoted Householder QR; its
//     error grows with cond(A_F), where the Gram form A_F^T (A_F A_F^T)^-1 grows with
//     cond(A_F)^2), refined on its own residual until the free variables are stationary;
//     the multipliers w_i = a_i^T (b - A x) of the bound variables are called zero only
//     within their rounding error at the box's largest |x|. So: the cost is minimal to
//     working precision on the free set the iteration ends with, and no multiplier has the
//     wrong sign by more than its rounding error. The result's accuracy is that of a
//     backward-stable least-squares solve: a relative error in x of about cond(A_F) * eps,
//     a residual within a few eps (|b| + |A| |x|) of the optimum. Singular values below
//     1e-7 sigma_1 count as zero (rank), as in numericalRank().
//  2. Least pressure: project `preferred` onto the minimiser set. Rank 2: a clamp of
//     t = n.(preferred - x1) to the box's interval on the line. Rank 1: the set is
//     {a.x = a.x1} in the box, projected by x(l) = clamp(preferred + l a) with l found
//     exactly on the piecewise-linear monotone a.x(l). Rank 0: clamp(preferred).
//
// Everything is fixed-size and allocation-free (the 30 Hz servo step).
#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "vine/kinematics.hpp"

namespace vine::servo {

using Matrix23 = Eigen::Matrix<double, 2, 3>;

/// minimise |A x - b|^2 over lower <= x <= upper; among minimisers, nearest to `preferred`.
struct BoxLeastSquaresProblem {
  Matrix23 A = Matrix23::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();
  Eigen::Vector3d upper = Eigen::Vector3d::Zero();
  Eigen::Vector3d preferred = Eigen::Vector3d::Zero();
};

enum class BoundState : std::uint8_t { kFree, kLower, kUpper };
using ActiveSet = std::array<BoundState, 3>;

struct BoxLeastSquaresResult {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  double residual_squared = 0.0;  // |A x - b|^2
  ActiveSet active{};             // BVLS's final bound states (warm start of the next call)
  int iterations = 0;             // BVLS subproblem solves
  int rank = 0;                   // numerical rank of A
  bool converged = false;         // false only if the iteration cap was hit (then x is
                                  // still feasible and no worse than the start)
};

/// Steps 1 and 2 above. Requires lower <= upper, all finite (VINE_DEMAND). `warm_start`, if
/// given, is the previous step's active set.
BoxLeastSquaresResult solveBoxLeastSquares(const BoxLeastSquaresProblem& problem,
                                           const ActiveSet* warm_start = nullptr);

/// Rank of a 2x3 matrix from its Gram matrix: 2 if det(A A^T) > 1e-14 tr(A A^T)^2 (the
/// singular-value ratio above ~1e-7), 1 if A != 0, else 0.
int numericalRank(const Matrix23& A);

/// argmin_x |A x - b| nearest to x0: x0 + A^+ (b - A x0) (complete orthogonal
/// decomposition). With x0 = 0 it is the pseudo-inverse solution A^+ b of Eq. 42.
Eigen::Vector3d nearestLeastSquaresSolution(const Matrix23& A, const Eigen::Vector2d& b,
                                            const Eigen::Vector3d& x0);

/// The unit null vector of a rank-2 2x3 matrix (rows a1, a2), along a1 x a2; from a
/// Householder QR of A^T, so that |A n| is at rounding level also for nearly parallel rows.
Eigen::Vector3d nullDirection(const Matrix23& A);

/// Bounds on the step's pressure rate (see above). rate_limit_kpa_per_s may be +infinity.
struct RateBounds {
  Eigen::Vector3d lower_kpa_per_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d upper_kpa_per_s = Eigen::Vector3d::Zero();
};
RateBounds stepRateBounds(const Pressures& setpoint_kpa, double max_pressure_kpa, double dt_s,
                          double rate_limit_kpa_per_s);

/// The baseline of Eq. 42: q_dot = J_s^+ e, each component clipped to the bounds.
Eigen::Vector3d clippedPseudoInverseRate(const Matrix23& J, const Eigen::Vector2d& e,
                                         const RateBounds& bounds);

}  // namespace vine::servo
