// The bounded solve as it was before its floating-point refinement (main at 128f2ad:
// free-set solve through the Gram matrix A_F^T (A_F A_F^T)^+, one gradient tolerance
// proportional to the bounds). Kept only as the baseline of BM_ServoBoxLeastSquares_Legacy,
// so the refined solver's cost is reported as a ratio to it measured in the same run; the
// servo never calls it. Exact copy of the former libvine/src/servo/bounded_least_squares.cpp
// solve path, in namespace vine::servo::legacy.
#include "legacy_box_least_squares.hpp"

#include <algorithm>
#include <cfloat>
#include <Eigen/Geometry>
#include <cmath>

#include "vine/demand.hpp"

namespace vine::servo::legacy {

// The former helpers, declared here so that the solve below calls these and not libvine's.
int numericalRank(const Matrix23& A);
Eigen::Vector3d nearestLeastSquaresSolution(const Matrix23& A, const Eigen::Vector2d& b,
                                            const Eigen::Vector3d& x0);
Eigen::Vector3d nullDirection(const Matrix23& A);

namespace {

constexpr double kRankTolerance = 1e-14;  // on det(G) / tr(G)^2 ~ (sigma_2 / sigma_1)^2
constexpr int kMaxIterations = 32;        // far above the 3-variable need (<= ~7)

// (A A^T)^+ for a 2x3 A, closed form: the inverse at rank 2, G / tr(G)^2 at rank 1 (for a
// rank-1 PSD G = l v v^T that is v v^T / l), 0 at rank 0.
Eigen::Matrix2d gramPseudoInverse(const Matrix23& A) {
  const Eigen::Matrix2d G = A * A.transpose();
  const double trace = G.trace();
  if (!(trace > DBL_MIN)) return Eigen::Matrix2d::Zero();
  const double det = G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0);
  if (det > kRankTolerance * trace * trace) {
    Eigen::Matrix2d inverse;
    inverse << G(1, 1), -G(0, 1), -G(1, 0), G(0, 0);
    return inverse / det;
  }
  return G / (trace * trace);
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
  Eigen::Vector3d x;  // box membership, per variable
  double gradient;    // KKT test on w = A^T (b - A x)
};

Tolerances tolerancesOf(const BoxLeastSquaresProblem& p) {
  Tolerances tol;
  const double bound_scale = std::max(p.lower.cwiseAbs().maxCoeff(), p.upper.cwiseAbs().maxCoeff());
  tol.x = 1e-13 * (Eigen::Vector3d::Ones() + p.lower.cwiseAbs() + p.upper.cwiseAbs());
  const double a = p.A.norm();
  tol.gradient = 1e-13 * a * (p.b.norm() + a * bound_scale) + DBL_MIN;
  return tol;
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
    const Matrix23 A_free = freeColumns(p.A, active);
    const Eigen::Vector3d z =
        x + A_free.transpose() * (gramPseudoInverse(A_free) * (p.b - p.A * x));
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
  double best_violation = tol.gradient;
  for (int i = 0; i < 3; ++i) {
    if (i == skip || active[i] == BoundState::kFree) continue;
    const double violation = active[i] == BoundState::kLower ? w[i] : -w[i];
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

// Step 2, rank 2: the minimisers are x1 + t n inside the box.
Eigen::Vector3d nearestOnLine(const BoxLeastSquaresProblem& p, const Eigen::Vector3d& x1) {
  const Eigen::Vector3d n = nullDirection(p.A);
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

// Step 2: least pressure, i.e. the minimiser nearest to `preferred`.
Eigen::Vector3d nearestMinimiser(const BoxLeastSquaresProblem& p, const Eigen::Vector3d& x1,
                                 int rank) {
  const Eigen::Vector3d x = rank == 2   ? nearestOnLine(p, x1)
                            : rank == 1 ? nearestOnPlane(p, x1)
                                        : p.preferred;
  return x.cwiseMax(p.lower).cwiseMin(p.upper);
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
  return x0 + A.transpose() * (gramPseudoInverse(A) * (b - A * x0));
}

Eigen::Vector3d nullDirection(const Matrix23& A) {
  const Eigen::Vector3d n = A.row(0).transpose().cross(A.row(1).transpose());
  const double norm = n.norm();
  VINE_DEMAND(norm > 0.0);
  return n / norm;
}

BoxLeastSquaresResult solveBoxLeastSquares(const BoxLeastSquaresProblem& p,
                                           const ActiveSet* warm_start) {
  VINE_DEMAND(p.A.allFinite() && p.b.allFinite() && p.preferred.allFinite());
  VINE_DEMAND(p.lower.allFinite() && p.upper.allFinite());
  VINE_DEMAND((p.lower.array() <= p.upper.array()).all());
  BoxLeastSquaresResult result;
  result.rank = numericalRank(p.A);
  bvls(p, warm_start, result);
  result.x = nearestMinimiser(p, result.x, result.rank);
  result.residual_squared = (p.A * result.x - p.b).squaredNorm();
  return result;
}

}  // namespace vine::servo::legacy
