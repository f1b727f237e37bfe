#include "vine/curvature_fit.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "vine/calibration.hpp"
#include "vine/demand.hpp"
#include "vine/number_text.hpp"

namespace vine {
namespace {

// Eq. 52 residual: k1 p / (k2 p + 1) - kappa_measured.
struct Eq52Residual {
  CurvatureSample sample;
  template <typename T>
  bool operator()(const T* k, T* residual) const {
    residual[0] = k[0] * sample.pressure_kpa / (k[1] * sample.pressure_kpa + 1.0) -
                  T(sample.curvature_per_m);
    return true;
  }
};

// Growth-trial residual: constantCurvatureTip(kappa_b, s) - p_measured (2 components).
struct GrowthTrialResidual {
  GrowthTrialPoint point;
  template <typename T>
  bool operator()(const T* curvature_per_m, T* residual) const {
    const Eigen::Matrix<T, 2, 1> tip = constantCurvatureTip(curvature_per_m[0], point.length_m);
    residual[0] = tip[0] - T(point.p_m[0]);
    residual[1] = tip[1] - T(point.p_m[1]);
    return true;
  }
};

void solveQuietly(ceres::Problem& problem) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.gradient_tolerance = 1e-18;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) throw std::runtime_error("curvature fit failed: " + summary.message);
}

// Covariance of one parameter block (DENSE_SVD), times the residual variance 2 cost / dof.
std::optional<Eigen::MatrixXd> scaledCovariance(ceres::Problem& problem, double* block, int size,
                                                int dof) {
  double cost = 0.0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{block, block}};
  if (!covariance.Compute(blocks, &problem)) return std::nullopt;
  Eigen::MatrixXd C(size, size);
  covariance.GetCovarianceBlock(block, block, C.data());  // symmetric: layout is irrelevant
  return Eigen::MatrixXd(C * (2.0 * cost / std::max(dof, 1)));
}

double rms(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return values.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(values.size()));
}

// Eq. 52 multiplied out, kappa = k1 p - k2 (p kappa), solved by linear least squares; k2 < 0
// (no saturation) falls back to the line through the origin.
Eigen::Vector2d linearEq52Start(const std::vector<CurvatureSample>& samples) {
  Eigen::MatrixXd A(samples.size(), 2);
  Eigen::VectorXd b(samples.size());
  for (std::size_t j = 0; j < samples.size(); ++j) {
    const CurvatureSample& s = samples[j];
    A(j, 0) = s.pressure_kpa;
    A(j, 1) = -s.pressure_kpa * s.curvature_per_m;
    b[j] = s.curvature_per_m;
  }
  Eigen::Vector2d k = A.colPivHouseholderQr().solve(b);
  if (!(k[1] >= 0.0)) k = Eigen::Vector2d(A.col(0).dot(b) / A.col(0).squaredNorm(), 0.0);
  return k.cwiseMax(0.0);
}

template <typename Check, typename Item>
void checkEach(const std::vector<Item>& items, const std::string& what, Check check) {
  for (std::size_t j = 0; j < items.size(); ++j) {
    try {
      check(items[j]);
    } catch (const InvalidInput& e) {
      throw InvalidInput(what + " " + std::to_string(j + 1) + ": " + e.what());
    }
  }
}

}  // namespace

void checkCurvatureSample(const CurvatureSample& s) {
  if (!std::isfinite(s.pressure_kpa) || s.pressure_kpa < 0.0) {
    throw InvalidInput("pressure_kpa: " + formatNumber(s.pressure_kpa) + " must be finite and >= 0");
  }
  // Eq. 52's curvature is the bend's magnitude, whatever its direction: a negative one is a
  // sign convention (or a column) mixed up, and would pull the fit toward no bend at all.
  if (!std::isfinite(s.curvature_per_m) || s.curvature_per_m < 0.0) {
    throw InvalidInput("curvature_per_m: " + formatNumber(s.curvature_per_m) +
                       " must be finite and >= 0 (Eq. 52 fits the curvature's magnitude: a growth trial "
                       "bending toward -y fits a negative one, give its absolute value)");
  }
}

CurvatureFit fitCurvatureCoefficients(const std::vector<CurvatureSample>& samples) {
  if (samples.size() < 3) {
    throw InvalidInput("Eq. 52 has 2 parameters: need at least 3 samples (got " +
                       std::to_string(samples.size()) + ")");
  }
  checkEach(samples, "sample", checkCurvatureSample);
  std::set<double> positive_pressures;
  for (const CurvatureSample& s : samples) {
    if (s.pressure_kpa > 0.0) positive_pressures.insert(s.pressure_kpa);
  }
  if (positive_pressures.size() < 2) {
    throw InvalidInput("pressure_kpa: the samples have " + std::to_string(positive_pressures.size()) +
                       " distinct positive pressure(s); k1 and k2 need at least 2 (nothing to "
                       "identify)");
  }
  Eigen::Vector2d k = linearEq52Start(samples);
  ceres::Problem problem;
  for (const CurvatureSample& s : samples) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Eq52Residual, 1, 2>(new Eq52Residual{s}),
                             nullptr, k.data());
  }
  problem.SetParameterLowerBound(k.data(), 0, 0.0);
  problem.SetParameterLowerBound(k.data(), 1, 0.0);
  solveQuietly(problem);

  CurvatureFit fit;
  fit.coefficients = {k[0], k[1]};
  for (const CurvatureSample& s : samples) {
    fit.residuals_per_m.push_back(fit.coefficients.curvatureAt(s.pressure_kpa) - s.curvature_per_m);
  }
  fit.rms_error_per_m = rms(fit.residuals_per_m);
  const auto C = scaledCovariance(problem, k.data(), 2, static_cast<int>(samples.size()) - 2);
  if (!C) fit.warnings.push_back("the covariance could not be computed: no std devs");
  if (k[1] <= 0.0) {
    fit.warnings.push_back("k2_per_kpa ended at its bound 0: the data show no saturation; its "
                           "std dev is not given");
  }
  if (C) fit.k1_std_per_m_kpa = std::sqrt((*C)(0, 0));
  if (C && k[1] > 0.0) fit.k2_std_per_kpa = std::sqrt((*C)(1, 1));
  return fit;
}

void checkGrowthTrialPoint(const GrowthTrialPoint& p) {
  if (!std::isfinite(p.length_m) || p.length_m <= 0.0) {
    throw InvalidInput("length_m: " + formatNumber(p.length_m) + " must be finite and > 0");
  }
  if (!p.p_m.allFinite()) throw InvalidInput("x_m, y_m: must be finite");
}

GrowthTrialFit fitGrowthTrialCurvature(const std::vector<GrowthTrialPoint>& points) {
  if (points.size() < 2) {
    throw InvalidInput("a growth trial needs at least 2 tip positions (got " +
                       std::to_string(points.size()) + ")");
  }
  checkEach(points, "point", checkGrowthTrialPoint);
  // Start: the circle through the origin tangent to +x, x^2 + y^2 = 2 y / kappa_b, fitted
  // linearly in kappa_b: minimise sum (kappa_b (x^2 + y^2) - 2 y)^2.
  double numerator = 0.0, denominator = 0.0;
  for (const GrowthTrialPoint& p : points) {
    const double r2 = p.p_m.squaredNorm();
    numerator += 2.0 * p.p_m.y() * r2;
    denominator += r2 * r2;
  }
  double curvature = denominator > 0.0 ? numerator / denominator : 0.0;
  ceres::Problem problem;
  for (const GrowthTrialPoint& p : points) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<GrowthTrialResidual, 2, 1>(new GrowthTrialResidual{p}),
        nullptr, &curvature);
  }
  solveQuietly(problem);

  GrowthTrialFit fit;
  fit.curvature_per_m = curvature;
  for (const GrowthTrialPoint& p : points) {
    fit.errors_m.push_back((constantCurvatureTip(curvature, p.length_m) - p.p_m).norm());
  }
  fit.rms_error_m = rms(fit.errors_m);
  const auto C = scaledCovariance(problem, &curvature, 1, 2 * static_cast<int>(points.size()) - 1);
  if (C) fit.curvature_std_per_m = std::sqrt((*C)(0, 0));
  return fit;
}

std::vector<GrowthTrialPoint> synthesizeGrowthTrial(const RobotParameters& robot, int spam_index,
                                                    double pressure_kpa, double step_m,
                                                    double noise_m, std::uint64_t seed) {
  if (spam_index < 0 || spam_index >= kNumSpams) throw InvalidInput("spam: must be 1, 2 or 3");
  if (!std::isfinite(pressure_kpa) || pressure_kpa < 0.0) {
    throw InvalidInput("pressure_kpa: must be finite and >= 0");
  }
  if (!std::isfinite(step_m) || step_m <= 0.0) throw InvalidInput("step_m: must be finite and > 0");
  if (!std::isfinite(noise_m) || noise_m < 0.0) throw InvalidInput("noise_m: must be finite and >= 0");
  const KinematicsModel model(robot);
  Pressures p = Pressures::Zero();
  p[spam_index] = pressure_kpa;
  const double length_at_unit_alpha_m = model.arcCoordinates(1.0, p)[0];  // l = alpha l(1, p)
  const double psi = robot.spams[spam_index].angle_rad;
  SyntheticRandom random(seed);
  std::vector<GrowthTrialPoint> trial;
  for (int k = 1; k * step_m <= robot.limits.alpha_max * length_at_unit_alpha_m * (1 + 1e-12); ++k) {
    const double alpha = k * step_m / length_at_unit_alpha_m;
    if (alpha < robot.limits.alpha_min) continue;
    const Eigen::Vector3d tip = model.tipPose(alpha, p).p_BaseTip_Base;
    // In the plane of bending: along the initial growth direction (base z) and toward psi_i.
    const Eigen::Vector2d in_plane(tip.z(), tip.x() * std::cos(psi) + tip.y() * std::sin(psi));
    trial.push_back({alpha * length_at_unit_alpha_m,
                     in_plane + noise_m * Eigen::Vector2d(random.normal(), random.normal())});
  }
  return trial;
}

}  // namespace vine
