// The box-constrained least squares of Eq. 44 (BVLS + least pressure) against brute-force
// enumeration of all 27 active sets on 10^4 random problems, the KKT conditions, the
// least-pressure choice among minimisers, rank-deficient problems, warm starts, the step
// bounds and the clipped pseudo-inverse baseline (Eq. 42).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cfloat>
#include <cmath>
#include <limits>

#include "support/test_helpers.hpp"
#include "vine/servo/bounded_least_squares.hpp"

namespace vine::servo {
namespace {

using vine::testing::Sampler;

// The reference: for every assignment of each variable to {lower, upper, free}, the free
// variables take the least-squares solution nearest to `preferred` (complete orthogonal
// decomposition in long double, independent of the solver's iteration); among the feasible candidates
// the least cost, then the least distance to `preferred`. Exact for the lexicographic
// problem: its solution lies in the relative interior of one face, where it is that face's
// candidate.
struct Reference {
  Eigen::Vector3d x;
  double cost;
};

// In long double (64-bit mantissa, 2^11 times finer than double), so that the reference
// stays right where the solver works at the limit of double precision (ill-conditioned free
// sets, nearly parallel columns, large bounds).
using Real = long double;
using Vector3r = Eigen::Matrix<Real, 3, 1>;
using Vector2r = Eigen::Matrix<Real, 2, 1>;

Reference bruteForce(const BoxLeastSquaresProblem& p) {
  const Eigen::Matrix<Real, 2, 3> A = p.A.cast<Real>();
  const Vector2r b = p.b.cast<Real>();
  const Vector3r lower = p.lower.cast<Real>(), upper = p.upper.cast<Real>();
  Vector3r best_x = Vector3r::Zero();
  Real best_cost = std::numeric_limits<Real>::infinity(), best_distance = best_cost;
  const Real cost_tol = 1e-10L * (b.squaredNorm() + 1e-300L) + 1e-13L * A.squaredNorm();
  const Real slack = 1e-9L * (1 + lower.cwiseAbs().maxCoeff() + upper.cwiseAbs().maxCoeff());
  for (int code = 0; code < 27; ++code) {
    Vector3r x = p.preferred.cast<Real>();
    int free_index[3], n_free = 0;
    for (int i = 0, c = code; i < 3; ++i, c /= 3) {
      if (c % 3 == 0) x[i] = lower[i];
      if (c % 3 == 1) x[i] = upper[i];
      if (c % 3 == 2) free_index[n_free++] = i;
    }
    if (n_free > 0) {
      Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic> A_free(2, n_free);
      for (int k = 0; k < n_free; ++k) A_free.col(k) = A.col(free_index[k]);
      const Vector2r residual = b - A * x;  // with free variables at `preferred`
      Eigen::CompleteOrthogonalDecomposition<decltype(A_free)> cod;
      cod.setThreshold(1e-12L);  // the solver's free-set rank cut
      cod.compute(A_free);
      const Eigen::Matrix<Real, Eigen::Dynamic, 1> step = cod.solve(residual);
      for (int k = 0; k < n_free; ++k) x[free_index[k]] += step[k];
    }
    if (((x - lower).array() < -slack).any() || ((x - upper).array() > slack).any()) continue;
    x = x.cwiseMax(lower).cwiseMin(upper);
    const Real cost = (A * x - b).squaredNorm();
    const Real distance = (x - p.preferred.cast<Real>()).squaredNorm();
    if (cost < best_cost - cost_tol || (cost <= best_cost + cost_tol && distance < best_distance)) {
      best_x = x;
      best_cost = cost;
      best_distance = distance;
    }
  }
  return {best_x.cast<double>(), static_cast<double>(best_cost)};
}

BoxLeastSquaresProblem randomProblem(Sampler& s, int kind) {
  BoxLeastSquaresProblem p;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) p.A(r, c) = s.uniform(-1, 1);
  }
  if (kind == 1) p.A.row(1) = s.uniform(-2, 2) * p.A.row(0);  // rank 1
  if (kind == 2) p.A.col(2) = s.uniform(-2, 2) * p.A.col(0);   // two parallel columns
  p.b = Eigen::Vector2d(s.uniform(-3, 3), s.uniform(-3, 3));
  for (int i = 0; i < 3; ++i) {
    // Step bounds contain 0; sometimes a pressure at 0 (lower = 0) or at p_max (upper = 0).
    p.lower[i] = s.uniform(0, 1) < 0.2 ? 0.0 : -s.uniform(0, 3);
    p.upper[i] = s.uniform(0, 1) < 0.2 ? 0.0 : s.uniform(0, 3);
  }
  p.preferred = Eigen::Vector3d(s.uniform(-5, 1), s.uniform(-5, 1), s.uniform(-5, 1));
  return p;
}

// KKT of min |A x - b|^2 on the box: w = A^T (b - A x) is 0 on free variables, <= 0 at a
// lower bound and >= 0 at an upper bound.
::testing::AssertionResult satisfiesKkt(const BoxLeastSquaresProblem& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d w = p.A.transpose() * (p.b - p.A * x);
  const double tol = 1e-9 * (1.0 + p.A.norm() * (p.b.norm() + p.A.norm() * x.norm()));
  for (int i = 0; i < 3; ++i) {
    if (x[i] < p.lower[i] - 1e-12 || x[i] > p.upper[i] + 1e-12) {
      return ::testing::AssertionFailure() << "x[" << i << "] outside the box";
    }
    const double on_bound = 1e-10 * (1.0 + std::fabs(p.lower[i]) + std::fabs(p.upper[i]));
    const bool at_lower = x[i] <= p.lower[i] + on_bound, at_upper = x[i] >= p.upper[i] - on_bound;
    if (at_lower && at_upper) continue;
    if (at_lower ? w[i] > tol : at_upper ? w[i] < -tol : std::fabs(w[i]) > tol) {
      return ::testing::AssertionFailure() << "KKT fails at " << i << ": w = " << w.transpose()
                                           << " x = " << x.transpose() << " lower "
                                           << p.lower.transpose() << " upper " << p.upper.transpose();
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(BoxLeastSquares, EqualsBruteForceOnTenThousandRandomProblems) {
  Sampler sampler(51);
  int max_iterations = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    const int kind = trial % 20 == 0 ? 1 : trial % 20 == 1 ? 2 : 0;  // 10% rank-deficient
    const BoxLeastSquaresProblem p = randomProblem(sampler, kind);
    const BoxLeastSquaresResult result = solveBoxLeastSquares(p);
    const Reference reference = bruteForce(p);
    ASSERT_TRUE(result.converged) << trial;
    EXPECT_NEAR(result.residual_squared, reference.cost, 1e-9 * (1 + reference.cost)) << trial;
    EXPECT_MATRIX_NEAR(result.x, reference.x, 1e-7 * (1 + reference.x.norm())) << "trial " << trial;
    EXPECT_TRUE(satisfiesKkt(p, result.x)) << trial;
    max_iterations = std::max(max_iterations, result.iterations);
  }
  EXPECT_LE(max_iterations, 12);
  std::printf("BVLS: at most %d subproblem solves per problem\n", max_iterations);
}

TEST(BoxLeastSquares, WarmStartGivesTheSameSolution) {
  Sampler sampler(52);
  for (int trial = 0; trial < 2000; ++trial) {
    const BoxLeastSquaresProblem p = randomProblem(sampler, 0);
    const BoxLeastSquaresResult cold = solveBoxLeastSquares(p);
    ActiveSet warm{};
    for (int i = 0; i < 3; ++i) {
      const int pick = static_cast<int>(sampler.uniform(0, 3));
      warm[i] = pick == 0 ? BoundState::kFree : pick == 1 ? BoundState::kLower : BoundState::kUpper;
    }
    const BoxLeastSquaresResult warmed = solveBoxLeastSquares(p, &warm);
    EXPECT_MATRIX_NEAR(warmed.x, cold.x, 1e-8 * (1 + cold.x.norm())) << trial;
  }
}

// Three sPAMs at 120 deg, straight: J's null direction is (1, 1, 1) (co-contraction). From
// p_k = (4, 4, 4) and an error needing a bend toward sPAM 1, the least-pressure step leaves
// one sPAM at zero pressure, and no other minimiser has a smaller next set-point.
TEST(BoxLeastSquares, PicksTheLeastPressureMinimiser) {
  Matrix23 J;
  for (int i = 0; i < 3; ++i) {
    const double psi = M_PI / 2 + 2 * M_PI * i / 3;
    J.col(i) = 0.2 * Eigen::Vector2d(std::cos(psi), std::sin(psi));
  }
  EXPECT_MATRIX_NEAR(nullDirection(J).cwiseAbs(), Eigen::Vector3d::Constant(1 / std::sqrt(3.0)),
                     1e-12);
  const Pressures p_k(4, 4, 4);
  const double dt = 1.0 / 30, p_max = 13.8;
  const RateBounds bounds = stepRateBounds(p_k, p_max, dt, HUGE_VAL);
  BoxLeastSquaresProblem problem;
  problem.A = J;
  problem.b = 0.2 * Eigen::Vector2d(0.0, 1.0) * 3.0;  // toward sPAM 1 (psi = 90 deg)
  problem.lower = bounds.lower_kpa_per_s;
  problem.upper = bounds.upper_kpa_per_s;
  problem.preferred = -p_k / dt;
  const BoxLeastSquaresResult result = solveBoxLeastSquares(problem);
  EXPECT_NEAR((J * result.x - problem.b).norm(), 0.0, 1e-12);
  const Pressures p_next = p_k + dt * result.x;
  EXPECT_NEAR(p_next.minCoeff(), 0.0, 1e-12) << p_next.transpose();
  // Scan the whole minimiser segment: nothing has a smaller |p_next|.
  const Eigen::Vector3d n = nullDirection(J);
  for (double t = -500; t <= 500; t += 0.5) {
    const Eigen::Vector3d x = result.x + t * n;
    const bool inside =
        ((x - problem.lower).array() >= 0).all() && ((x - problem.upper).array() <= 0).all();
    if (!inside) continue;
    EXPECT_GE((p_k + dt * x).norm(), p_next.norm() - 1e-12) << t;
  }
  // The pseudo-inverse instead keeps the co-contraction (its step has no null component).
  const Eigen::Vector3d x_pinv = clippedPseudoInverseRate(J, problem.b, bounds);
  EXPECT_GT((p_k + dt * x_pinv).minCoeff(), 1.0);
}

TEST(BoxLeastSquares, ZeroMatrixClampsThePreferredPoint) {
  BoxLeastSquaresProblem p;
  p.b = Eigen::Vector2d(1, 2);
  p.lower = Eigen::Vector3d(-1, -1, 0);
  p.upper = Eigen::Vector3d(1, 1, 1);
  p.preferred = Eigen::Vector3d(-3, 0.5, 4);
  const BoxLeastSquaresResult result = solveBoxLeastSquares(p);
  EXPECT_EQ(result.rank, 0);
  EXPECT_MATRIX_NEAR(result.x, Eigen::Vector3d(-1, 0.5, 1), 0.0);
}

// A hard case: two nearly parallel columns (det of the first two 7e-5), bounds +-1e4
// on them and [0, 1] on the third, preferred 0. The first two columns alone fit b exactly
// (x = (9285.000, -9285.714, 0)); the Gram-matrix solve returned a residual of 5.6e-8.
TEST(BoxLeastSquares, NearlyParallelColumnsFitExactly) {
  BoxLeastSquaresProblem p;
  p.A << 0.7, 0.7, 0.2, 0.6, 0.5999, -0.6;
  p.b = Eigen::Vector2d(-0.5, 0.5);
  p.lower = Eigen::Vector3d(-1e4, -1e4, 0.0);
  p.upper = Eigen::Vector3d(1e4, 1e4, 1.0);
  const BoxLeastSquaresResult result = solveBoxLeastSquares(p);
  ASSERT_TRUE(result.converged);
  const Reference reference = bruteForce(p);
  EXPECT_LT(reference.cost, 1e-24);
  // Rounding of A x at |x| ~ 1e4: a few eps * 1e4 ~ 1e-12 in each residual component.
  EXPECT_LT(std::sqrt(result.residual_squared), 1e-11) << result.x.transpose();
  EXPECT_MATRIX_NEAR(result.x, reference.x, 1e-6);
  EXPECT_TRUE(satisfiesKkt(p, result.x));
}

// |cost - optimum| within what rounding of the residual at this x allows: a residual
// accurate to dr = 1e3 eps (|b| + |A| |x|) changes the cost by 2 |r| dr + dr^2.
double costTolerance(const BoxLeastSquaresProblem& p, const Eigen::Vector3d& x, double optimum) {
  const double dr = 1e3 * DBL_EPSILON * (p.b.cwiseAbs() + p.A.cwiseAbs() * x.cwiseAbs()).norm();
  return 2.0 * std::sqrt(optimum) * dr + dr * dr + 1e-12 * (1.0 + optimum);
}

// Ill-conditioned problems: the second column is the first plus a perturbation of relative
// size 1e-2 .. 1e-6 (singular-value ratios of A kept above 1e-6, off the rank cut of 1e-7), bounds
// up to 1e7 (the second case: bounds ~6e6, sigma_2 / sigma_1 ~ 2e-6, where a
// stationarity test proportional to the bounds stopped at a residual of 1.36 against an
// optimum of 0.23). The cost must equal the long-double reference's to rounding, and KKT
// hold.
TEST(BoxLeastSquares, IllConditionedAndLargeBoundsReachTheOptimum) {
  Sampler sampler(54);
  int worse = 0, tried = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    BoxLeastSquaresProblem p;
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 3; ++c) p.A(r, c) = sampler.uniform(-1, 1);
    }
    const double delta = std::pow(10.0, sampler.uniform(-6, -2));
    p.A.col(1) = p.A.col(0) + delta * Eigen::Vector2d(sampler.uniform(-1, 1), sampler.uniform(-1, 1));
    if (trial % 3 == 0) p.A.col(2) = -sampler.uniform(0.5, 2) * p.A.col(0);  // three nearly parallel
    const Eigen::Vector2d sigma = Eigen::JacobiSVD<Matrix23>(p.A).singularValues();
    if (sigma[1] < 1e-6 * sigma[0]) continue;  // keep off the rank cut of 1e-7 (ambiguous rank)
    ++tried;
    const double scale = std::pow(10.0, sampler.uniform(0, 7));
    for (int i = 0; i < 3; ++i) {
      p.lower[i] = sampler.uniform(0, 1) < 0.3 ? 0.0 : -scale * sampler.uniform(0, 1);
      p.upper[i] = sampler.uniform(0, 1) < 0.3 ? 0.0 : scale * sampler.uniform(0, 1);
    }
    p.b = Eigen::Vector2d(sampler.uniform(-3, 3), sampler.uniform(-3, 3));
    p.preferred = Eigen::Vector3d::Zero();
    const BoxLeastSquaresResult result = solveBoxLeastSquares(p);
    const Reference reference = bruteForce(p);
    ASSERT_TRUE(result.converged) << trial;
    const double tol = costTolerance(p, result.x, reference.cost);
    if (result.residual_squared > reference.cost + tol) ++worse;
    EXPECT_NEAR(result.residual_squared, reference.cost, tol)
        << "trial " << trial << " x = " << result.x.transpose()
        << " reference " << reference.x.transpose();
    EXPECT_TRUE(satisfiesKkt(p, result.x)) << trial;
  }
  EXPECT_EQ(worse, 0);
  EXPECT_GT(tried, 2000);
}

TEST(StepBounds, NextSetPointStaysInRangeAndRateLimitIntersects) {
  Sampler sampler(53);
  for (int trial = 0; trial < 1000; ++trial) {
    const Pressures p = sampler.pressures(13.8);
    const double dt = sampler.uniform(0.01, 0.2);
    const double limit = trial % 2 ? HUGE_VAL : sampler.uniform(1, 50);
    const RateBounds b = stepRateBounds(p, 13.8, dt, limit);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(p[i] + dt * b.lower_kpa_per_s[i], std::max(0.0, p[i] - dt * limit), 1e-12);
      EXPECT_NEAR(p[i] + dt * b.upper_kpa_per_s[i], std::min(13.8, p[i] + dt * limit), 1e-12);
      EXPECT_LE(b.lower_kpa_per_s[i], 0.0);
      EXPECT_GE(b.upper_kpa_per_s[i], 0.0);
    }
  }
}

TEST(ClippedPseudoInverse, IsEq42WhenInsideAndClipsOtherwise) {
  Matrix23 J;
  J << 0.1, -0.05, -0.05, 0.0, 0.0866, -0.0866;
  const Eigen::Vector2d e(0.01, -0.02);
  RateBounds wide{Eigen::Vector3d::Constant(-100), Eigen::Vector3d::Constant(100)};
  const Eigen::Vector3d x = clippedPseudoInverseRate(J, e, wide);
  EXPECT_MATRIX_NEAR(x, (J.transpose() * (J * J.transpose()).inverse() * e).eval(), 1e-14);
  RateBounds tight{Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(100)};
  const Eigen::Vector3d clipped = clippedPseudoInverseRate(J, e, tight);
  EXPECT_MATRIX_NEAR(clipped, x.cwiseMax(0.0), 0.0);
}

}  // namespace
}  // namespace vine::servo
