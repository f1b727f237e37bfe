#include "internal.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vine/demand.hpp"

namespace vine::calibration_internal {
namespace {

// Directions with relative singular value below sqrt(1e-14) (Ceres' DENSE_SVD test) are
// treated as not identified by the data.
constexpr double kRankTolerance = 1e-7;

}  // namespace

Identifiability analyseJacobian(CalibrationProblem& p, const std::vector<int>& free) {
  double cost = 0.0;
  ceres::CRSMatrix crs;
  p.problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  }
  VINE_DEMAND(J.cols() == static_cast<Eigen::Index>(free.size()));
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  Identifiability id;
  for (Eigen::Index k = 0; k < sigma.size(); ++k) {
    const double relative = sigma[0] > 0.0 ? sigma[k] / sigma[0] : 0.0;
    if (relative >= kRankTolerance) continue;
    Eigen::VectorXd direction = Eigen::VectorXd::Zero(slot::kCount);
    for (std::size_t f = 0; f < free.size(); ++f) direction[free[f]] = svd.matrixV()(f, k);
    id.null_directions.push_back(direction);
    id.relative_singular_values.push_back(relative);
  }
  return id;
}

// Which physical values depend on an unidentified direction or on a slot at its bound.
std::array<bool, slot::kCount> unreliableValues(const Identifiability& id,
                                                const std::vector<int>& at_bound,
                                                const Eigen::Matrix<double, 18, 18>& D) {
  std::array<bool, slot::kCount> involved{};
  for (const Eigen::VectorXd& d : id.null_directions) {
    for (int k = 0; k < slot::kCount; ++k) involved[k] = involved[k] || std::abs(d[k]) >= 0.05;
  }
  for (int k : at_bound) involved[k] = true;
  std::array<bool, slot::kCount> unreliable{};
  for (int j = 0; j < slot::kCount; ++j) {
    for (int k = 0; k < slot::kCount; ++k) unreliable[j] = unreliable[j] || (involved[k] && D(j, k) != 0.0);
  }
  return unreliable;
}

std::vector<int> slotsAtBound(const CalibrationProblem& p, const std::vector<int>& free) {
  std::vector<int> at_bound;
  for (const Bound& b : p.bounds) {
    if (std::find(free.begin(), free.end(), b.slot) == free.end()) continue;
    const double v = p.q[b.slot];
    if (v <= b.lower * (1.0 + 1e-6) || v >= b.upper - 1e-6 * b.upper) at_bound.push_back(b.slot);
  }
  return at_bound;
}

// Std devs of the physical values: Ceres' covariance of the internal vector (DENSE_SVD, the
// unidentified directions dropped), mapped by D_internal_physical and scaled by the residual
// variance 2 cost / (N - p) unless the residuals are already whitened by the known noise.
std::optional<SlotVector<double>> physicalVariances(CalibrationProblem& p, const Identifiability& id,
                                                    double variance_scale) {
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  options.null_space_rank = static_cast<int>(id.null_directions.size());
  ceres::Covariance covariance(options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{p.q.data(), p.q.data()}};
  if (!covariance.Compute(blocks, &p.problem)) return std::nullopt;
  Eigen::Matrix<double, 18, 18, Eigen::RowMajor> C_internal;
  covariance.GetCovarianceBlock(p.q.data(), p.q.data(), C_internal.data());
  const Eigen::Matrix<double, 18, 18> D = D_internal_physical(p.q, p.scales);
  return SlotVector<double>((D * C_internal * D.transpose()).diagonal() * variance_scale);
}

std::string describeDirection(const Eigen::VectorXd& direction, double relative_singular_value) {
  std::string text = "the data cannot identify the direction";
  for (int k = 0; k < slot::kCount; ++k) {
    if (std::abs(direction[k]) < 0.05) continue;
    char weight[32];
    std::snprintf(weight, sizeof weight, " %+.2f ", direction[k]);
    text += weight + kSlotNames[k];
  }
  char tail[96];
  std::snprintf(tail, sizeof tail, " (relative singular value %.1e); these get no std dev",
                relative_singular_value);
  return text + tail;
}

}  // namespace vine::calibration_internal
