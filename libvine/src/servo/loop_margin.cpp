#include "vine/servo/loop_margin.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "vine/demand.hpp"

namespace vine::servo {
namespace {

// exp(-dt / tau), with tau = 0 the instantaneous response.
double lagDecay(double dt_s, double tau_s) {
  if (tau_s > 0.0) return std::exp(-dt_s / tau_s);
  return dt_s > 0.0 ? 0.0 : 1.0;
}

// The map from (x_k, y_{k-1}, r_{k-1}, c_{k-1}, ..., c_{k-m-1}) to the next frame's state.
Eigen::MatrixXd oneFrameMap(const Gains& gains, const SampledLoop& loop, double g) {
  const double T = loop.frame_period_s;
  const int m = static_cast<int>(std::floor(loop.delay_s / T));
  const double d = loop.delay_s - m * T;
  const int n = 4 + m;
  const auto unit = [n](int i) {
    Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(n);
    e(i) = 1.0;
    return e;
  };
  const int X = 0, Y = 1, R = 2;
  const auto C = [](int j) { return 3 + j; };  // c_{k-1-j}
  const double a = loop.rate_filter_time_constant_s > 0.0
                       ? -std::expm1(-T / loop.rate_filter_time_constant_s)
                       : 1.0;
  const Eigen::RowVectorXd y_k = g * unit(X);
  const Eigen::RowVectorXd r_k = (1.0 - a) * unit(R) + (a / T) * (y_k - unit(Y));
  const Eigen::RowVectorXd c_k = unit(C(0)) + T * (-gains.kp_per_s * y_k - gains.kd * r_k);
  const Eigen::RowVectorXd c_before = unit(C(m));                    // c_{k-m-1} until t_k + d
  const Eigen::RowVectorXd c_after = m == 0 ? c_k : unit(C(m - 1));  // c_{k-m} from t_k + d
  const double E1 = lagDecay(d, loop.pressure_time_constant_s);
  const double E2 = lagDecay(T - d, loop.pressure_time_constant_s);
  const Eigen::RowVectorXd x_mid = c_before + E1 * (unit(X) - c_before);
  const Eigen::RowVectorXd x_next = c_after + E2 * (x_mid - c_after);

  Eigen::MatrixXd A(n, n);
  A.row(X) = x_next;
  A.row(Y) = y_k;
  A.row(R) = r_k;
  A.row(C(0)) = c_k;
  for (int j = 1; j <= m; ++j) A.row(C(j)) = unit(C(j - 1));
  return A;
}

bool stable(const Gains& gains, const SampledLoop& loop, double g) {
  return loopSpectralRadius(gains, loop, g) < 1.0;
}

// The boundary between a stable `lo` and an unstable `hi` of a one-parameter family.
template <typename IsStable>
double bisectBoundary(double lo, double hi, const IsStable& is_stable) {
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (is_stable(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

double loopSpectralRadius(const Gains& gains, const SampledLoop& loop, double jacobian_ratio) {
  VINE_DEMAND(loop.frame_period_s > 0.0 && loop.delay_s >= 0.0 &&
              loop.pressure_time_constant_s >= 0.0 && loop.rate_filter_time_constant_s >= 0.0);
  const Eigen::MatrixXd A = oneFrameMap(gains, loop, jacobian_ratio);
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, /*computeEigenvectors=*/false)
      .eigenvalues()
      .cwiseAbs()
      .maxCoeff();
}

double gainMargin(const Gains& gains, const SampledLoop& loop, double max_ratio) {
  const auto is_stable = [&](double g) { return stable(gains, loop, g); };
  double last_stable = 0.0;
  for (double g = 1e-3; g <= max_ratio; g *= 1.05) {
    if (!is_stable(g)) return last_stable > 0.0 ? bisectBoundary(last_stable, g, is_stable) : 0.0;
    last_stable = g;
  }
  return max_ratio;
}

double delayMarginS(const Gains& gains, const SampledLoop& loop, double max_delay_s) {
  const auto is_stable = [&](double delay_s) {
    SampledLoop delayed = loop;
    delayed.delay_s = delay_s;
    return stable(gains, delayed, 1.0);
  };
  if (!is_stable(0.0)) return 0.0;
  const double step_s = loop.frame_period_s / 20.0;
  for (double delay_s = step_s; delay_s <= max_delay_s; delay_s += step_s) {
    if (!is_stable(delay_s)) return bisectBoundary(delay_s - step_s, delay_s, is_stable);
  }
  return max_delay_s;
}

}  // namespace vine::servo
