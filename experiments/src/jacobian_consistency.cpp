#include "vine/experiments/jacobian_consistency.hpp"

#include <algorithm>
#include <cmath>

#include "vine/angles.hpp"
#include "vine/servo/image_jacobian.hpp"
#include "vine/workspace.hpp"

namespace vine::experiments {
namespace {

// Pressure columns of each kind at q.
std::array<Eigen::MatrixXd, kJacobianKinds> jacobiansAt(const KinematicsModel& model, double alpha, const Pressures& p) {
  servo::ImageJacobianPoint at;
  at.alpha = alpha;
  at.pressures_kpa = p;
  const PhysicalJacobian J = model.physicalJacobian(alpha, p);
  return {Eigen::MatrixXd(servo::modelImageJacobian(model, at)), Eigen::MatrixXd(J.block<3, 3>(3, 1)),
          Eigen::MatrixXd(J.block<3, 3>(0, 1))};
}

ConsistencySummary summarise(const std::vector<ConsistencySample>& samples, int kind) {
  ConsistencySummary s;
  s.ratio_min = HUGE_VAL;
  s.ratio_max = -HUGE_VAL;
  double angle_sum = 0.0;
  for (const ConsistencySample& sample : samples) {
    const ColumnComparison& c = sample.kinds[kind];
    for (int i = 0; i < kNumSpams; ++i) {
      s.ratio_min = std::min(s.ratio_min, c.ratio[i]);
      s.ratio_max = std::max(s.ratio_max, c.ratio[i]);
      s.angle_max_deg = std::max(s.angle_max_deg, c.angle_deg[i]);
      angle_sum += c.angle_deg[i];
    }
    s.eq48_max_abs = std::max(s.eq48_max_abs, std::fabs(c.eq48));
    s.eq49_max_deg = std::max(s.eq49_max_deg, c.eq49_deg);
  }
  s.angle_mean_deg = samples.empty() ? 0.0 : angle_sum / (kNumSpams * samples.size());
  return s;
}

}  // namespace

const char* jacobianKindName(JacobianKind kind) {
  switch (kind) {
    case JacobianKind::kImage: return "image";
    case JacobianKind::kAngular: return "physical_angular";
    case JacobianKind::kLinear: return "physical_linear";
  }
  return "?";
}

ColumnComparison compareColumns(const Eigen::MatrixXd& J, const Eigen::MatrixXd& J0) {
  ColumnComparison c;
  double norm_sum = 0.0, norm0_sum = 0.0, angle_sum = 0.0;
  for (int i = 0; i < kNumSpams; ++i) {
    const double n = J.col(i).norm(), n0 = J0.col(i).norm();
    c.ratio[i] = n / n0;
    c.angle_deg[i] = std::acos(std::clamp(J.col(i).dot(J0.col(i)) / (n * n0), -1.0, 1.0)) * kDegPerRad;
    norm_sum += n;
    norm0_sum += n0;
    angle_sum += c.angle_deg[i];
  }
  c.eq48 = (norm_sum - norm0_sum) / norm_sum;  // Eq. 48 (the means' 1/3 cancel)
  c.eq49_deg = angle_sum / kNumSpams;          // Eq. 49
  return c;
}

JacobianConsistency jacobianConsistency(const KinematicsModel& model, std::uint64_t samples, std::uint64_t seed) {
  WorkspaceSweepOptions sweep;
  sweep.samples = samples;
  sweep.seed = seed;
  JacobianConsistency out;
  out.samples.reserve(samples);
  sweepWorkspace(model, sweep, [&](const std::vector<WorkspaceSample>& chunk) {
    for (const WorkspaceSample& w : chunk) {
      const auto J = jacobiansAt(model, w.alpha, w.pressures_kpa);
      const auto J0 = jacobiansAt(model, w.alpha, Pressures::Zero());
      ConsistencySample s{w.alpha, w.pressures_kpa, w.p_BaseTip_Base, {}};
      for (int k = 0; k < kJacobianKinds; ++k) s.kinds[k] = compareColumns(J[k], J0[k]);
      out.samples.push_back(s);
    }
  });
  for (int k = 0; k < kJacobianKinds; ++k) out.summary[k] = summarise(out.samples, k);
  return out;
}

}  // namespace vine::experiments
