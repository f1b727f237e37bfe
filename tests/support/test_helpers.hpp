#pragma once
// Shared test helpers: one matrix comparison that prints both sides, and seeded samples.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>
#include <sstream>

#include "vine/kinematics.hpp"

namespace vine::testing {

inline constexpr double kEps = 2.220446049250313e-16;
inline const double kSqrtEps = 1.4901161193847656e-08;

template <typename A, typename B>
::testing::AssertionResult matricesNear(const A& actual, const B& expected, double tolerance) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols()) {
    return ::testing::AssertionFailure() << "size mismatch";
  }
  const double error = (actual - expected).cwiseAbs().maxCoeff();
  if (error <= tolerance) return ::testing::AssertionSuccess();
  Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "\n", "[", "]");
  std::ostringstream s;
  s << "max |difference| " << error << " > " << tolerance << "\nactual:\n"
    << actual.format(fmt) << "\nexpected:\n" << expected.format(fmt);
  return ::testing::AssertionFailure() << s.str();
}

#define EXPECT_MATRIX_NEAR(actual, expected, tol) \
  EXPECT_TRUE(::vine::testing::matricesNear((actual), (expected), (tol)))

/// Seeded random robots and joints (non-symmetric: unequal k_i, angles off 120 deg).
class Sampler {
 public:
  explicit Sampler(std::uint64_t seed) : rng_(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }

  RobotParameters robot() {
    RobotParameters r = RobotParameters::paperDefault();
    r.backbone.diameter_m = uniform(0.02, 0.08);
    r.backbone.equilibrium_length_m = uniform(0.2, 2.0);
    r.backbone.axial_stiffness_n_per_m = uniform(100, 2000);
    r.backbone.bending_stiffness_nm_per_rad = uniform(0.01, 0.2);
    const double layout_offset_deg = uniform(0.0, 360.0);  // any layout: the sPAMs anywhere round the tube
    for (int i = 0; i < 3; ++i) {
      r.spams[i].angle_rad = (layout_offset_deg + 120.0 * i + uniform(-20, 20)) * M_PI / 180.0;
      r.spams[i].equilibrium_length_m = r.backbone.equilibrium_length_m * uniform(0.75, 0.98);
      r.spams[i].stiffness_per_kpa_n_per_m = uniform(2, 40);
    }
    return r;
  }

  Pressures pressures(double max_kpa) {
    return Pressures(uniform(0, max_kpa), uniform(0, max_kpa), uniform(0, max_kpa));
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace vine::testing
