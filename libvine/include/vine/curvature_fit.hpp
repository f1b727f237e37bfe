#pragma once
// Curvature against pressure (paper Sec. V-B): the Eq. 52 fit of Fig. 14, and the curvature of
// one growth trial at constant pressure from its tip positions over length (Fig. 15).
//
// Eq. 52: with one sPAM at pressure p the backbone curvature is kappa_b = k1 p / (k2 p + 1)
// (KinematicsModel::curvatureCoefficients gives k1, k2 exactly from a robot). Fitted by Ceres
// from (p, kappa_b) pairs, started from the linear least-squares solution of
// kappa_b = k1 p - k2 (p kappa_b), which is Eq. 52 multiplied out.
//
// Growth trial: by Eqs. 25-26 a robot grown at constant pressure keeps its curvature, so its
// tip traces a circle through the base, tangent to the initial growth direction. In the plane
// of bending (the overhead camera's view) with the base at the origin and growth starting
// along +x, the tip at backbone length s is
//
//     (x, y) = (sin(kappa_b s) / kappa_b, (1 - cos(kappa_b s)) / kappa_b)
//            = (s g(t), kappa_b s^2 f(t)),  t = (kappa_b s)^2   (arc_functions.hpp),
//
// smooth through kappa_b = 0 and signed (kappa_b > 0 bends toward +y). The start value is the
// circle through the origin tangent to +x fitted algebraically: x^2 + y^2 = 2 y / kappa_b.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "vine/arc_functions.hpp"
#include "vine/kinematics.hpp"

namespace vine {

struct CurvatureSample {
  double pressure_kpa = 0.0;
  double curvature_per_m = 0.0;
};

/// Throws vine::InvalidInput naming the column if a value is not finite or p < 0.
void checkCurvatureSample(const CurvatureSample& sample);

struct CurvatureFit {
  KinematicsModel::CurvatureCoefficients coefficients{0.0, 0.0};  // k1 [1/(m kPa)], k2 [1/kPa]
  std::optional<double> k1_std_per_m_kpa, k2_std_per_kpa;  // scaled by 2 cost / (N - 2)
  std::vector<double> residuals_per_m;                     // fitted - measured
  double rms_error_per_m = 0.0;
  std::vector<std::string> warnings;
};

/// Eq. 52 fit with k1, k2 >= 0. Throws vine::InvalidInput for fewer than 3 samples, a bad sample
/// ("sample 2: pressure_kpa: ...") or fewer than two distinct positive pressures.
CurvatureFit fitCurvatureCoefficients(const std::vector<CurvatureSample>& samples);

/// One tip position of a growth trial, in the plane of bending (base at the origin, growth
/// starting along +x), with the backbone length at which it was taken.
struct GrowthTrialPoint {
  double length_m = 0.0;
  Eigen::Vector2d p_m = Eigen::Vector2d::Zero();
};

void checkGrowthTrialPoint(const GrowthTrialPoint& point);  // length > 0, all finite

struct GrowthTrialFit {
  double curvature_per_m = 0.0;
  std::optional<double> curvature_std_per_m;  // scaled by 2 cost / (2 N - 1)
  std::vector<double> errors_m;               // |model - measured| per point
  double rms_error_m = 0.0;
};

/// Throws vine::InvalidInput for fewer than 2 points or a bad point ("point 3: length_m: ...").
GrowthTrialFit fitGrowthTrialCurvature(const std::vector<GrowthTrialPoint>& points);

/// The tip of a constant-curvature robot of length s (the model of a growth trial, above).
template <typename T>
Eigen::Matrix<T, 2, 1> constantCurvatureTip(const T& curvature_per_m, double length_m) {
  const T bend = curvature_per_m * length_m;  // theta = kappa_b s
  T f, g, cos_theta;
  arcFunctionsFG(bend * bend, f, g, cos_theta);
  return Eigen::Matrix<T, 2, 1>(length_m * g, bend * length_m * f);
}

/// A synthetic growth trial of `robot` with only sPAM `spam_index` at `pressure_kpa`: the tip at
/// every `step_m` of backbone length up to alpha_max (in the plane of bending), with Gaussian
/// position noise (SyntheticRandom, seeded).
std::vector<GrowthTrialPoint> synthesizeGrowthTrial(const RobotParameters& robot, int spam_index,
                                                    double pressure_kpa, double step_m,
                                                    double noise_m, std::uint64_t seed);

}  // namespace vine
