#pragma once
// Smooth functions of t = theta^2 that the constant-curvature kinematics needs, with
// Taylor series near t = 0 so that they (and their derivatives) are exact through the
// straight configuration. Templated on the scalar so that Ceres Jets pass through.
//
//   f(t)   = (1 - cos theta) / theta^2        = 1/2 - t/24 + t^2/720 - ...
//   g(t)   = sin theta / theta                = 1 - t/6 + t^2/120 - ...
//   h(t)   = (theta - sin theta) / theta^3    = 1/6 - t/120 + t^2/5040 - ...
//   f_t(t) = df/dt = (g - 2 f) / (2 t)        = -1/24 + 2 t/720 - ...
//   g_t(t) = dg/dt = (cos theta - g) / (2 t)  = -1/6 + 2 t/120 - ...
//
// Below t = kSeriesThresholdT the series (six terms, remainder < 1e-19) are used; above it
// the closed forms lose at most ~12 eps / t ~ 7e-14 relative to cancellation.
#include <cmath>

namespace vine {

inline constexpr double kSeriesThresholdT = 0.04;  // theta < 0.2 rad

template <typename T>
struct ArcFunctions {
  T f, g, h, f_t, g_t;
  T cos_theta;
};

namespace internal {
template <typename T>
T horner6(const T& t, double c0, double c1, double c2, double c3, double c4, double c5) {
  return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))));
}
}  // namespace internal

/// f and g only (the forward-kinematics hot path); t = theta^2 >= 0.
template <typename T>
void arcFunctionsFG(const T& t, T& f, T& g, T& cos_theta) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (t < kSeriesThresholdT) {
    f = internal::horner6(t, 1.0 / 2, -1.0 / 24, 1.0 / 720, -1.0 / 40320, 1.0 / 3628800,
                          -1.0 / 479001600);
    g = internal::horner6(t, 1.0, -1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880,
                          -1.0 / 39916800);
    cos_theta = 1.0 - t * f;
  } else {
    const T theta = sqrt(t);
    cos_theta = cos(theta);
    f = (1.0 - cos_theta) / t;
    g = sin(theta) / theta;
  }
}

/// All five functions (the Jacobian path); t = theta^2 >= 0.
template <typename T>
ArcFunctions<T> arcFunctions(const T& t) {
  ArcFunctions<T> a;
  arcFunctionsFG(t, a.f, a.g, a.cos_theta);
  if (t < kSeriesThresholdT) {
    a.h = internal::horner6(t, 1.0 / 6, -1.0 / 120, 1.0 / 5040, -1.0 / 362880, 1.0 / 39916800,
                            -1.0 / 6227020800);
    a.f_t = internal::horner6(t, -1.0 / 24, 2.0 / 720, -3.0 / 40320, 4.0 / 3628800,
                              -5.0 / 479001600, 6.0 / 87178291200);
    a.g_t = internal::horner6(t, -1.0 / 6, 2.0 / 120, -3.0 / 5040, 4.0 / 362880,
                              -5.0 / 39916800, 6.0 / 6227020800);
  } else {
    a.h = (1.0 - a.g) / t;  // (theta - sin theta) / theta^3
    a.f_t = (a.g - 2.0 * a.f) / (2.0 * t);
    a.g_t = (a.cos_theta - a.g) / (2.0 * t);
  }
  return a;
}

}  // namespace vine
