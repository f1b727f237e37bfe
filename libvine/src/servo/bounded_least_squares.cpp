#include "vine/servo/bounded_least_squares.hpp"

#include <algorithm>
#include <cfloat>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <cmath>

#include "vine/demand.hpp"

namespace vine::servo {
namespace {

constexpr double kRankTolerance = 1e-14;  // on det(G) / tr(G)^2 ~ (sigma_2 / sigma_1)^2
constexpr double kPivotTolerance = 1e-7;  // A^+'s rank (Eq. 42, BVLS's start): |r_kk| / |r_11|,
                                          // the singular-value ratio of kRankTolerance
// The free-set solve's rank cut is at rounding level instead: a free set whose columns are
// nearly parallel (sigma_2 / sigma_1 below 1e-7) still fits what their difference can fit
// within the box, else its free variables are not stationary.
constexpr double kFreeSetPivotTolerance = 1e-12;
constexpr int kMaxIterations = 32;        // far above the 3-variable need (<= ~7)
constexpr int kMaxRefinements = 3;        // of the free-set solve (one is almost always enough)
// Rounding of w_i = a_i^T (b - A x): |fl(w_i) - w_i| <= ~(n + 2) eps |a_i| (|b| + |A||x|)
// (Higham, Accuracy and Stability, sec. 3.5); a margin of 16 over that bound.
constexpr double kGradientRounding = 16.0 * 5.0 * DBL_EPSILON;

// A^+ of a 2x3 A (complete orthogonal decomposition; pivots below pivot_tolerance |r_11|
// count as zero).
Eigen::CompleteOrthogonalDecomposition<Matrix23> pseudoInverseOf(const Matrix23& A,
                                                                 double pivot_tolerance) {
  Eigen::CompleteOrthogonalDecomposition<Matrix23> decomposition;
  decomposition.setThreshold(pivot_tolerance);
  decomposition.compute(A);
  return decomposition;
}

Matrix23 freeColumns(const Matrix23& A, const ActiveSet& active) {
  Matrix23 A_free = A;
  for (int i = 0; i < 3; ++i) {
    if (active[i] != BoundState::kFree) A_free.col(i).setZero();
  }
  return A_free;
}

double boundValue(const BoxLeastSquaresProblem& p, int i, BoundState state) {
  return state == BoundState::kLower ? p.lower[i] : p.upper[i];
}

struct Tolerances {
  Eigen::Vector3d x;         // box membership, per variable
  Eigen::Vector3d gradient;  // KKT test on w_i = a_i^T (b - A x), per variable
};

// The gradient tolerance is the rounding error of w at the largest x the box allows, so a
// multiplier is called zero only when it is zero to working precision (not, as with a
// tolerance proportional to the bounds, whenever sigma_2 |r| is small).
Tolerances tolerancesOf(const BoxLeastSquaresProblem& p) {
  Tolerances tol;
  tol.x = 1e-13 * (Eigen::Vector3d::Ones() + p.lower.cwiseAbs() + p.upper.cwiseAbs());
  const Eigen::Vector3d x_bound = p.lower.cwiseAbs().cwiseMax(p.upper.cwiseAbs());
  const Eigen::Vector2d residual_scale = p.b.cwiseAbs() + p.A.cwiseAbs() * x_bound;
  for (int i = 0; i < 3; ++i) {
    tol.gradient[i] = kGradientRounding * p.A.col(i).cwiseAbs().dot(residual_scale) + DBL_MIN;
  }
  return tol;
}

// The free variables are stationary: |a_i^T (b - A x)| within rounding for every free i.
bool freeVariablesStationary(const BoxLeastSquaresProblem& p, const Tolerances& tol,
                             const ActiveSet& active, const Eigen::Vector3d& x) {
  const Eigen::Vector3d w = p.A.transpose() * (p.b - p.A * x);
  for (int i = 0; i < 3; ++i) {
    if (active[i] == BoundState::kFree && std::fabs(w[i]) > tol.gradient[i]) return false;
  }
  return true;
}

// The least-squares solution on the free set nearest to x: z = x + A_F^+ (b - A x), with
// A_F^+ from a complete orthogonal decomposition of A_F (Householder QR with column
// pivoting: the error grows with cond(A_F), not with cond(A_F)^2 as through the Gram
// matrix), then iterative refinement on the new residual until the free variables are
// stationary (Higham sec. 20.5: one step with a residual in working precision gives a
// backward-stable solution). Fixed-size: no allocation.
Eigen::Vector3d freeSetSolution(const BoxLeastSquaresProblem& p, const Tolerances& tol,
                                const ActiveSet& active, const Eigen::Vector3d& x) {
  const Eigen::CompleteOrthogonalDecomposition<Matrix23> decomposition =
      pseudoInverseOf(freeColumns(p.A, active), kFreeSetPivotTolerance);
  Eigen::Vector3d z = x + decomposition.solve(Eigen::Vector2d(p.b - p.A * x));
  for (int k = 0; k < kMaxRefinements && !freeVariablesStationary(p, tol, active, z); ++k) {
    z += decomposition.solve(Eigen::Vector2d(p.b - p.A * z));
  }
  return z;
}

// Start: the nearest least-squares solution to clamp(preferred), clamped to the box; the
// clamped variables start bound (Stark-Parker's "unconstrained start"), or the warm start.
void initialise(const BoxLeastSquaresProblem& p, const ActiveSet* warm, Eigen::Vector3d& x,
                ActiveSet& active) {
  const Eigen::Vector3d start = p.preferred.cwiseMax(p.lower).cwiseMin(p.upper);
  const Eigen::Vector3d z = warm ? start : nearestLeastSquaresSolution(p.A, p.b, start);
  for (int i = 0; i < 3; ++i) {
    if (warm) {
      active[i] = (*warm)[i];
    } else {
      active[i] = z[i] <= p.lower[i] ? BoundState::kLower
                  : z[i] >= p.upper[i] ? BoundState::kUpper
                                       : BoundState::kFree;
    }
    x[i] = active[i] == BoundState::kFree ? std::clamp(z[i], p.lower[i], p.upper[i])
                                           : boundValue(p, i, active[i]);
  }
}

// BVLS inner loop: move x toward the least-squares solution on the free set, binding each
// variable that would leave the box, until that solution is feasible. Returns false if the
// just-freed variable `freed` was bound again at a zero step (a rounding-level violation).
bool solveOnFreeSet(const BoxLeastSquaresProblem& p, const Tolerances& tol, int freed,
                    Eigen::Vector3d& x, ActiveSet& active, int& iterations) {
  for (int pass = 0; pass < 4; ++pass) {
    ++iterations;
    const Eigen::Vector3d z = freeSetSolution(p, tol, active, x);
    double step = 1.0;
    int blocking = -1;
    for (int i = 0; i < 3; ++i) {
      if (active[i] != BoundState::kFree) continue;
      const double target = z[i] < p.lower[i] - tol.x[i]   ? p.lower[i]
                            : z[i] > p.upper[i] + tol.x[i] ? p.upper[i]
                                                           : z[i];
      if (target == z[i]) continue;
      const double fraction = (target - x[i]) / (z[i] - x[i]);
      if (fraction < step) {
        step = std::max(fraction, 0.0);
        blocking = i;
      }
    }
    if (blocking < 0) {
      for (int i = 0; i < 3; ++i) {
        if (active[i] == BoundState::kFree) x[i] = std::clamp(z[i], p.lower[i], p.upper[i]);
      }
      return true;
    }
    if (blocking == freed && step == 0.0) {
      active[freed] = x[freed] <= p.lower[freed] ? BoundState::kLower : BoundState::kUpper;
      return false;
    }
    x += step * (z - x);
    for (int i = 0; i < 3; ++i) {  // bind the blocker and any free variable now on a bound
      if (active[i] != BoundState::kFree) continue;
      if (i == blocking || x[i] <= p.lower[i] + tol.x[i] || x[i] >= p.upper[i] - tol.x[i]) {
        active[i] = x[i] - p.lower[i] <= p.upper[i] - x[i] ? BoundState::kLower
                                                          : BoundState::kUpper;
        x[i] = boundValue(p, i, active[i]);
      }
    }
  }
  return true;
}

// The bound variable whose multiplier most violates KKT (w_i > 0 at a lower bound, w_i < 0
// at an upper bound, w = A^T (b - A x)), skipping `skip`; -1 if KKT holds.
int mostViolating(const BoxLeastSquaresProblem& p, const Tolerances& tol,
                  const Eigen::Vector3d& x, const ActiveSet& active, int skip) {
  const Eigen::Vector3d w = p.A.transpose() * (p.b - p.A * x);
  int best = -1;
  double best_violation = 1.0;  // in units of the variable's rounding tolerance
  for (int i = 0; i < 3; ++i) {
    if (i == skip || active[i] == BoundState::kFree) continue;
    const double violation = (active[i] == BoundState::kLower ? w[i] : -w[i]) / tol.gradient[i];
    if (violation > best_violation && p.lower[i] < p.upper[i]) {
      best_violation = violation;
      best = i;
    }
  }
  return best;
}

// Step 1: Stark-Parker BVLS.
void bvls(const BoxLeastSquaresProblem& p, const ActiveSet* warm, BoxLeastSquaresResult& r) {
  const Tolerances tol = tolerancesOf(p);
  initialise(p, warm, r.x, r.active);
  solveOnFreeSet(p, tol, -1, r.x, r.active, r.iterations);
  int skip = -1;
  while (r.iterations < kMaxIterations) {
    const int j = mostViolating(p, tol, r.x, r.active, skip);
    if (j < 0) {
      r.converged = true;
      return;
    }
    r.active[j] = BoundState::kFree;
    skip = solveOnFreeSet(p, tol, j, r.x, r.active, r.iterations) ? -1 : j;
  }
}

// Step 2, rank 2: the minimisers are x1 + t n inside the box (n: the null direction, unit).
Eigen::Vector3d nearestOnLine(const BoxLeastSquaresProblem& p, const Eigen::Vector3d& x1,
                              const Eigen::Vector3d& n) {
  double t_min = -HUGE_VAL, t_max = HUGE_VAL;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(n[i]) < 1e-14) continue;
    const double t_a = (p.lower[i] - x1[i]) / n[i], t_b = (p.upper[i] - x1[i]) / n[i];
    t_min = std::max(t_min, std::min(t_a, t_b));
    t_max = std::min(t_max, std::max(t_a, t_b));
  }
  const double t = std::clamp(n.dot(p.preferred - x1), std::min(t_min, 0.0), std::max(t_max, 0.0));
  return x1 + t * n;
}

// Step 2, rank 1: the minimisers are {x in box : a.x = c}; x(l) = clamp(preferred + l a) and
// phi(l) = a.x(l) is nondecreasing and piecewise linear with breakpoints where a coordinate
// reaches a bound, so l solves phi(l) = c on the bracketing piece.
Eigen::Vector3d nearestOnPlane(const BoxLeastSquaresProblem& p, const Eigen::Vector3d& x1) {
  const int row = p.A.row(0).squaredNorm() >= p.A.row(1).squaredNorm() ? 0 : 1;
  const Eigen::Vector3d a = p.A.row(row).transpose().normalized();
  const double c = a.dot(x1);
  auto at = [&](double l) {
    return (p.preferred + l * a).cwiseMax(p.lower).cwiseMin(p.upper).eval();
  };
  std::array<double, 6> breaks{};
  int count = 0;
  for (int i = 0; i < 3; ++i) {
    if (a[i] == 0.0) continue;
    breaks[count++] = (p.lower[i] - p.preferred[i]) / a[i];
    breaks[count++] = (p.upper[i] - p.preferred[i]) / a[i];
  }
  for (int k = 1; k < count; ++k) {  // insertion sort of <= 6 values
    for (int m = k; m > 0 && breaks[m] < breaks[m - 1]; --m) std::swap(breaks[m], breaks[m - 1]);
  }
  double previous_l = breaks[0], previous_phi = a.dot(at(previous_l));
  if (previous_phi >= c) return at(previous_l);
  for (int k = 1; k < count; ++k) {
    const double phi = a.dot(at(breaks[k]));
    if (phi >= c) {
      const double slope = (phi - previous_phi) / (breaks[k] - previous_l);
      return at(slope > 0.0 ? previous_l + (c - previous_phi) / slope : breaks[k]);
    }
    previous_l = breaks[k];
    previous_phi = phi;
  }
  return at(breaks[count - 1]);
}

// sigma_1 / sigma_2 of a rank-2 2x3 A from its Gram matrix: tr(G) / sqrt(det G) (within a
// factor 2).
double conditionNumber(const Matrix23& A) {
  const Eigen::Matrix2d G = A * A.transpose();
  return G.trace() / std::sqrt(G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0));
}

// Step 2: least pressure, i.e. the minimiser nearest to `preferred`. Rank 2: a variable that
// BVLS left on a bound with a nonzero multiplier, and along which the null direction is zero
// to working precision (|n_i| within its error, ~eps cond(A)), stays on its bound (n_i set
// to 0): in exact arithmetic n_i = 0 for it, and moving by the box's width along a
// rounding-level n_i would leave the face the minimisers lie in.
Eigen::Vector3d nearestMinimiser(const BoxLeastSquaresProblem& p, const Eigen::Vector3d& x1,
                                 const ActiveSet& active, int rank) {
  if (rank == 0) return p.preferred.cwiseMax(p.lower).cwiseMin(p.upper);
  if (rank == 1) return nearestOnPlane(p, x1).cwiseMax(p.lower).cwiseMin(p.upper);
  const Tolerances tol = tolerancesOf(p);
  const Eigen::Vector3d w = p.A.transpose() * (p.b - p.A * x1);
  Eigen::Vector3d n = nullDirection(p.A);
  const double n_rounding = 1e3 * DBL_EPSILON * conditionNumber(p.A);
  for (int i = 0; i < 3; ++i) {
    if (active[i] != BoundState::kFree && std::fabs(w[i]) > tol.gradient[i] &&
        std::fabs(n[i]) <= n_rounding) {
      n[i] = 0.0;
    }
  }
  return nearestOnLine(p, x1, n).cwiseMax(p.lower).cwiseMin(p.upper);
}

// After step 2 has moved x along the minimiser set (by up to the box's width, along a
// direction exact only to rounding), the variables strictly inside the box get one
// minimum-norm correction back to stationarity, kept if it stays in the box.
Eigen::Vector3d restoreStationarity(const BoxLeastSquaresProblem& p, const Eigen::Vector3d& x) {
  ActiveSet inside{};
  for (int i = 0; i < 3; ++i) {
    inside[i] = x[i] <= p.lower[i]   ? BoundState::kLower
                : x[i] >= p.upper[i] ? BoundState::kUpper
                                     : BoundState::kFree;
  }
  const Tolerances tol = tolerancesOf(p);
  if (freeVariablesStationary(p, tol, inside, x)) return x;
  const Eigen::Vector3d z =
      x + pseudoInverseOf(freeColumns(p.A, inside), kFreeSetPivotTolerance)
              .solve(Eigen::Vector2d(p.b - p.A * x));
  const bool in_box = (z.array() >= p.lower.array()).all() && (z.array() <= p.upper.array()).all();
  return in_box ? z : x;
}

}  // namespace

int numericalRank(const Matrix23& A) {
  const Eigen::Matrix2d G = A * A.transpose();
  const double trace = G.trace();
  if (!(trace > DBL_MIN)) return 0;
  const double det = G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0);
  return det > kRankTolerance * trace * trace ? 2 : 1;
}

Eigen::Vector3d nearestLeastSquaresSolution(const Matrix23& A, const Eigen::Vector2d& b,
                                            const Eigen::Vector3d& x0) {
  return x0 + pseudoInverseOf(A, kPivotTolerance).solve(Eigen::Vector2d(b - A * x0));
}

// The third column of Q in the Householder QR of A^T is orthogonal to both rows to working
// precision (|A n| ~ eps |A|, whatever the conditioning), where the normalised cross product
// a1 x a2 has |A n| ~ eps |A| sigma_1 / sigma_2: moving a minimiser along it by the box's
// width would change the fitted value. Signed as the cross product.
Eigen::Vector3d nullDirection(const Matrix23& A) {
  const Eigen::Vector3d cross = A.row(0).transpose().cross(A.row(1).transpose());
  VINE_DEMAND(cross.norm() > 0.0);
  const Eigen::HouseholderQR<Eigen::Matrix<double, 3, 2>> qr(A.transpose());
  const Eigen::Vector3d n = qr.householderQ() * Eigen::Vector3d::UnitZ();
  return n.dot(cross) >= 0.0 ? n : (-n).eval();
}

BoxLeastSquaresResult solveBoxLeastSquares(const BoxLeastSquaresProblem& p,
                                           const ActiveSet* warm_start) {
  VINE_DEMAND(p.A.allFinite() && p.b.allFinite() && p.preferred.allFinite());
  VINE_DEMAND(p.lower.allFinite() && p.upper.allFinite());
  VINE_DEMAND((p.lower.array() <= p.upper.array()).all());
  BoxLeastSquaresResult result;
  result.rank = numericalRank(p.A);
  bvls(p, warm_start, result);
  result.x = restoreStationarity(p, nearestMinimiser(p, result.x, result.active, result.rank));
  result.residual_squared = (p.A * result.x - p.b).squaredNorm();
  return result;
}

RateBounds stepRateBounds(const Pressures& setpoint_kpa, double max_pressure_kpa, double dt_s,
                          double rate_limit_kpa_per_s) {
  VINE_DEMAND(dt_s > 0.0 && rate_limit_kpa_per_s > 0.0);
  RateBounds bounds;
  for (int i = 0; i < 3; ++i) {
    const double p = std::clamp(setpoint_kpa[i], 0.0, max_pressure_kpa);
    bounds.lower_kpa_per_s[i] = std::max(-p / dt_s, -rate_limit_kpa_per_s);
    bounds.upper_kpa_per_s[i] = std::min((max_pressure_kpa - p) / dt_s, rate_limit_kpa_per_s);
  }
  return bounds;
}

Eigen::Vector3d clippedPseudoInverseRate(const Matrix23& J, const Eigen::Vector2d& e,
                                         const RateBounds& bounds) {
  return nearestLeastSquaresSolution(J, e, Eigen::Vector3d::Zero())
      .cwiseMax(bounds.lower_kpa_per_s)
      .cwiseMin(bounds.upper_kpa_per_s);
}

}  // namespace vine::servo
