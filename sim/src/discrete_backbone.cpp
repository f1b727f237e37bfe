#include "vine/sim/discrete_backbone.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "vine/demand.hpp"

namespace vine::sim {
namespace {

constexpr double kFiniteDifferenceStep = 1e-7;  // [m or rad]
constexpr double kArmijo = 1e-4;

/// log(cosh(z)) without overflow, z >= 0.
double logCosh(double z) { return z + std::log1p(std::exp(-2.0 * z)) - 0.6931471805599453; }

}  // namespace

DiscreteBackbone::DiscreteBackbone(const RobotParameters& robot, const RobotPhysics& physics,
                                   bool saturation)
    : robot_(robot),
      segments_(physics.segments),
      solver_(physics.solver),
      saturation_(saturation),
      max_tension_per_kpa_n_(physics.spam_force.max_tension_per_kpa_n) {
  robot_.validate();
  physics.validate();
  const int n = 3 * segments_;
  for (Eigen::VectorXd* v : {&x_, &trial_x_, &gradient_, &trial_gradient_, &direction_, &fd_gradient_}) {
    v->setZero(n);
  }
  hessian_.setZero(n, n);
  // Sizes the factor's storage now, so no step allocates. Not `factor_ = LDLT(n)`: that
  // constructor leaves the factor's ComputationInfo unset and the move copied it (undefined
  // behaviour, caught by UBSan: "not a valid value for type 'ComputationInfo'").
  factor_.compute(hessian_);
  node_mass_.assign(segments_ + 1, 0.0);
  for (auto* v : {&p_node_, &p_work_}) v->assign(segments_ + 1, Eigen::Vector3d::Zero());
  for (auto* v : {&R_node_, &R_work_}) v->assign(segments_ + 1, Eigen::Matrix3d::Identity());
}

void DiscreteBackbone::setConditions(double alpha, const Pressures& p, const BackboneLoad& load) {
  VINE_DEMAND(alpha > 0.0 && p.minCoeff() >= 0.0 && p.allFinite());
  const double n = segments_;
  const BackboneParameters& b = robot_.backbone;
  alpha_ = alpha;
  // Eqs. 10-12 with the growth scaling of Eqs. 21-23.
  axial_stiffness_ = n * b.axial_stiffness_n_per_m / alpha;
  bending_stiffness_ = n * b.bending_stiffness_nm_per_rad / alpha;
  rest_length_ = alpha * b.equilibrium_length_m / n;
  const double c = 0.5 * b.diameter_m;
  for (int i = 0; i < kNumSpams; ++i) {
    const SpamParameters& s = robot_.spams[i];
    SpamSegment& seg = spam_[i];
    seg.a = Eigen::Vector3d(1.0, -c * std::cos(s.angle_rad), -c * std::sin(s.angle_rad));
    seg.stiffness = n * s.stiffness_per_kpa_n_per_m * p[i] / alpha;
    seg.rest_length = alpha * s.equilibrium_length_m / n;
    seg.max_tension = saturation_ ? max_tension_per_kpa_n_ * p[i] : 0.0;
  }
  gravity_Base_ = load.gravity_Base_mps2;
  const double segment_mass = load.backbone_kg_per_m * alpha * b.equilibrium_length_m / n;
  node_mass_[0] = 0.0;  // the base is fixed: its potential is constant
  for (int k = 1; k < segments_; ++k) node_mass_[k] = segment_mass;
  node_mass_[segments_] = 0.5 * segment_mass + load.tip_kg;
}

bool DiscreteBackbone::gravityActive() const {
  if (gravity_Base_.squaredNorm() == 0.0) return false;
  for (double m : node_mass_) {
    if (m > 0.0) return true;
  }
  return false;
}

double DiscreteBackbone::segmentElastic(const Eigen::Vector3d& x, Eigen::Vector3d* gradient,
                                        Eigen::Matrix3d* hessian, bool with_energy) const {
  const double axial_stretch = x[0] - rest_length_;
  double energy = with_energy ? 0.5 * axial_stiffness_ * axial_stretch * axial_stretch +
                                    0.5 * bending_stiffness_ * (x[1] * x[1] + x[2] * x[2])
                              : 0.0;
  if (gradient) *gradient = Eigen::Vector3d(axial_stiffness_ * axial_stretch, bending_stiffness_ * x[1], bending_stiffness_ * x[2]);
  if (hessian) *hessian = Eigen::Vector3d(axial_stiffness_, bending_stiffness_, bending_stiffness_).asDiagonal();
  for (const SpamSegment& s : spam_) {
    if (s.stiffness <= 0.0) continue;
    const double e = s.a.dot(x) - s.rest_length;  // sPAM stretch in this segment
    double tension, tangent;
    if (s.max_tension <= 0.0) {  // linear spring, Eqs. 2-3
      if (with_energy) energy += 0.5 * s.stiffness * e * e;
      tension = s.stiffness * e;
      tangent = s.stiffness;
    } else if (e <= 0.0) {       // slack: an sPAM never pushes
      continue;
    } else {                     // T = T_max tanh(e / e_sat), e_sat = T_max / K_i^(N)
      const double e_sat = s.max_tension / s.stiffness;
      const double th = std::tanh(e / e_sat);
      if (with_energy) energy += s.max_tension * e_sat * logCosh(e / e_sat);
      tension = s.max_tension * th;
      tangent = s.stiffness * (1.0 - th * th);
    }
    if (gradient) *gradient += tension * s.a;
    if (hessian) *hessian += tangent * s.a * s.a.transpose();
  }
  return energy;
}

void DiscreteBackbone::forwardPass(const Eigen::VectorXd& X, int first_segment,
                                   std::vector<Eigen::Vector3d>& p,
                                   std::vector<Eigen::Matrix3d>& R) const {
  p[0].setZero();
  R[0].setIdentity();
  for (int j = first_segment; j < segments_; ++j) {
    const Eigen::Vector3d x = X.segment<3>(3 * j);
    p[j + 1] = p[j] + R[j] * tipPositionFromArcCoordinates(x);
    R[j + 1] = R[j] * tipRotationFromArcCoordinates(x);
  }
}

double DiscreteBackbone::gravityPotential(const std::vector<Eigen::Vector3d>& p) const {
  double potential = 0.0;
  for (int k = 1; k <= segments_; ++k) potential -= node_mass_[k] * gravity_Base_.dot(p[k]);
  return potential;
}

void DiscreteBackbone::addGravityGradient(const Eigen::VectorXd& X,
                                          const std::vector<Eigen::Vector3d>& p,
                                          const std::vector<Eigen::Matrix3d>& R,
                                          Eigen::VectorXd& gradient) {
  // Backward pass: F_e = sum_{k>=e} m_k g, M_e = sum_{k>=e} (p_k - p_e) x m_k g.
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  for (int e = segments_; e >= 1; --e) {
    if (e < segments_) moment += (p[e + 1] - p[e]).cross(force);
    force += node_mass_[e] * gravity_Base_;
    const int j = e - 1;  // the segment ending at node e starts at node j
    Eigen::Matrix<double, 6, 1> wrench_start;
    wrench_start << R[j].transpose() * force, R[j].transpose() * moment;
    gradient.segment<3>(3 * j) -= D_x_tipTwist(X.segment<3>(3 * j)).transpose() * wrench_start;
  }
}

double DiscreteBackbone::totalEnergy(const Eigen::VectorXd& X, Eigen::VectorXd* gradient, bool with_energy) {
  forwardPass(X, 0, p_work_, R_work_);
  double energy = with_energy ? gravityPotential(p_work_) : 0.0;
  Eigen::Vector3d g;
  for (int j = 0; j < segments_; ++j) {
    energy += segmentElastic(X.segment<3>(3 * j), gradient ? &g : nullptr, nullptr, with_energy);
    if (gradient) gradient->segment<3>(3 * j) = g;
  }
  if (gradient && gravityActive()) addGravityGradient(X, p_work_, R_work_, *gradient);
  if (contact_) energy += contactEnergy(X, p_work_, R_work_, gradient);
  return energy;
}

double DiscreteBackbone::energyAndGradient(const Eigen::VectorXd& X, Eigen::VectorXd& gradient) {
  VINE_DEMAND(X.size() == 3 * segments_);
  gradient.resize(3 * segments_);
  return totalEnergy(X, &gradient);
}

bool DiscreteBackbone::unchangedSinceLastSolve(double alpha, const Pressures& p, const BackboneLoad& load) const {
  return report_.converged && !(contact_ && contact_->stateChanged()) && alpha == alpha_ && p == pressures_kpa_ && load.gravity_Base_mps2 == load_.gravity_Base_mps2 &&
         load.backbone_kg_per_m == load_.backbone_kg_per_m && load.tip_kg == load_.tip_kg;
}

const ShapeSolveReport& DiscreteBackbone::solve(double alpha, const Pressures& pressures_kpa,
                                                const BackboneLoad& load) {
  if (unchangedSinceLastSolve(alpha, pressures_kpa, load)) {
    report_.iterations = 0;
    report_.hessian_updates = 0;
    return report_;
  }
  const double previous_alpha = alpha_;
  setConditions(alpha, pressures_kpa, load);
  pressures_kpa_ = pressures_kpa;
  load_ = load;
  if (previous_alpha <= 0.0) {  // first solve: straight at rest
    for (int j = 0; j < segments_; ++j) x_.segment<3>(3 * j) = Eigen::Vector3d(rest_length_, 0.0, 0.0);
  } else if (alpha != previous_alpha) {
    x_ *= alpha / previous_alpha;  // growth invariance (Eqs. 25-26) as the warm start
    if (contact_) contact_->followGrowth(previous_alpha, alpha);  // tip eversion
  }
  report_ = ShapeSolveReport{};
  if (contact_) {
    solveWithContact();
  } else if (gravityActive() || always_general_) {
    solveGeneral();
  } else {
    solveUniform();
  }
  forwardPass(x_, 0, p_node_, R_node_);
  return report_;
}

void DiscreteBackbone::solveUniform() {
  // All segments alike: minimise one segment's convex energy (3 unknowns), then copy.
  Eigen::Vector3d x = x_.segment<3>(0), g;
  Eigen::Matrix3d H;
  double energy = segmentElastic(x, &g, &H);
  for (; report_.iterations < solver_.max_iterations; ++report_.iterations) {
    report_.gradient_norm = g.cwiseAbs().maxCoeff();
    if (report_.gradient_norm <= solver_.gradient_tolerance) break;
    const Eigen::Vector3d step = -H.ldlt().solve(g);
    const double slope = g.dot(step);
    double t = 1.0;
    Eigen::Vector3d trial = x + step, trial_g;
    Eigen::Matrix3d trial_H;
    double trial_energy = segmentElastic(trial, &trial_g, &trial_H);
    const double slack = 64.0 * 2.2e-16 * (std::abs(energy) + 1.0);
    while (trial_energy > energy + kArmijo * t * slope + slack && t > 1e-8) {
      t *= 0.5;
      trial = x + t * step;
      trial_energy = segmentElastic(trial, &trial_g, &trial_H);
    }
    x = trial;
    g = trial_g;
    H = trial_H;
    energy = trial_energy;
  }
  report_.gradient_norm = g.cwiseAbs().maxCoeff();
  report_.converged = report_.gradient_norm <= solver_.gradient_tolerance;
  for (int j = 0; j < segments_; ++j) x_.segment<3>(3 * j) = x;
}

void DiscreteBackbone::refreshHessian() {
  ++report_.hessian_updates;
  hessian_.setZero();
  Eigen::Matrix3d block;
  for (int j = 0; j < segments_; ++j) {
    segmentElastic(x_.segment<3>(3 * j), nullptr, &block);
    hessian_.block<3, 3>(3 * j, 3 * j) = block;
  }
  if (gravityActive()) {
    // Gravity part: forward differences of the analytic gravity gradient, column by column.
    // Perturbing x_j changes the nodes beyond j only: the forward pass restarts at j.
    forwardPass(x_, 0, p_node_, R_node_);
    trial_gradient_.setZero();
    addGravityGradient(x_, p_node_, R_node_, trial_gradient_);
    for (int c = 0; c < 3 * segments_; ++c) {
      trial_x_ = x_;
      trial_x_[c] += kFiniteDifferenceStep;
      p_work_ = p_node_;
      R_work_ = R_node_;
      forwardPass(trial_x_, c / 3, p_work_, R_work_);
      fd_gradient_.setZero();
      addGravityGradient(trial_x_, p_work_, R_work_, fd_gradient_);
      hessian_.col(c) += (fd_gradient_ - trial_gradient_) / kFiniteDifferenceStep;
    }
    for (int r = 0; r < 3 * segments_; ++r) {
      for (int c = r + 1; c < 3 * segments_; ++c) {
        const double mean = 0.5 * (hessian_(r, c) + hessian_(c, r));
        hessian_(r, c) = hessian_(c, r) = mean;
      }
    }
  }
  if (contact_) addContactHessian();
  factor_.compute(hessian_);
  if (factor_.info() != Eigen::Success || factor_.vectorD().minCoeff() <= 0.0) {
    // Not positive definite (e.g. a heavy tip above the base): the elastic part alone is.
    for (int r = 0; r < 3 * segments_; ++r) {
      for (int c = 0; c < 3 * segments_; ++c) {
        if (r / 3 != c / 3) hessian_(r, c) = 0.0;
      }
    }
    for (int j = 0; j < segments_; ++j) {
      segmentElastic(x_.segment<3>(3 * j), nullptr, &block);
      hessian_.block<3, 3>(3 * j, 3 * j) = block;
    }
    if (contact_) addContactHessian();  // positive semi-definite: the sum stays definite
    factor_.compute(hessian_);
  }
  factor_valid_ = true;
}

void DiscreteBackbone::lineSearch(double slope) {
  // Backtracking (Armijo) on the potential; energies closer than rounding count as equal.
  const double energy = totalEnergy(x_, nullptr);
  const double slack = 64.0 * 2.2e-16 * (std::abs(energy) + 1.0);
  for (double t = 1.0; t > 1e-8; t *= 0.5) {
    trial_x_ = x_ + t * direction_;
    if (totalEnergy(trial_x_, &trial_gradient_) <= energy + kArmijo * t * slope + slack) {
      x_.swap(trial_x_);
      gradient_.swap(trial_gradient_);
      return;
    }
  }
  factor_valid_ = false;
}

void DiscreteBackbone::solveGeneral() {
  totalEnergy(x_, &gradient_, false);
  for (; report_.iterations < solver_.max_iterations; ++report_.iterations) {
    const double gradient_norm = gradient_.cwiseAbs().maxCoeff();
    report_.gradient_norm = gradient_norm;
    if (gradient_norm <= solver_.gradient_tolerance) break;
    if (contact_ && touching_ != touching_at_refresh_) factor_valid_ = false;  // contacts came or went
    if (!factor_valid_) refreshHessian();
    direction_ = factor_.solve(gradient_);
    direction_ = -direction_;
    const double slope = gradient_.dot(direction_);
    if (!(slope < 0.0)) {  // a stale Hessian can point uphill: refresh and retry
      factor_valid_ = false;
      continue;
    }
    // The full Newton step, accepted on the gradient alone when it halves |g| (the usual
    // case near the solution, and no energy needed); otherwise backtracking on the energy.
    trial_x_ = x_ + direction_;
    totalEnergy(trial_x_, &trial_gradient_, false);
    if (trial_gradient_.cwiseAbs().maxCoeff() <= 0.5 * gradient_norm) {
      x_.swap(trial_x_);
      gradient_.swap(trial_gradient_);
    } else {
      lineSearch(slope);
    }
    if (gradient_.cwiseAbs().maxCoeff() > solver_.hessian_refresh_ratio * gradient_norm) {
      factor_valid_ = false;
    }
  }
  report_.gradient_norm = gradient_.cwiseAbs().maxCoeff();
  report_.converged = report_.gradient_norm <= solver_.gradient_tolerance;
}

// ---- contact (contact.hpp) ----------------------------------------------------------------

void DiscreteBackbone::setContact(const BackboneContact& contact) {
  VINE_DEMAND(contact.sampleCount() > 0 && contact.sampleSegment(contact.sampleCount() - 1) == segments_ - 1);
  contact_ = contact;
  const std::size_t samples = static_cast<std::size_t>(contact.sampleCount());
  sample_q_.assign(samples, Eigen::Vector3d::Zero());
  sample_force_.assign(samples, Eigen::Vector3d::Zero());
  touching_.assign(samples, 0);
  touching_at_refresh_.assign(samples, 0);
  sample_jacobian_.setZero(3, 3 * segments_);
  segment_twist_.assign(segments_, Eigen::Matrix<double, 6, 3>::Zero());
  report_.converged = false;  // the next solve feels the scene
}

Eigen::Vector3d DiscreteBackbone::samplePosition(const Eigen::VectorXd& X, const std::vector<Eigen::Vector3d>& p,
                                                 const std::vector<Eigen::Matrix3d>& R, int s) const {
  const int j = contact_->sampleSegment(s);
  const double t = contact_->sampleFraction(s);
  if (t == 1.0) return p[j + 1];
  const Eigen::Vector3d x_sub = t * X.segment<3>(3 * j);  // a sub-arc
  return p[j] + R[j] * tipPositionFromArcCoordinates(x_sub);
}

double DiscreteBackbone::contactEnergy(const Eigen::VectorXd& X, const std::vector<Eigen::Vector3d>& p,
                                       const std::vector<Eigen::Matrix3d>& R, Eigen::VectorXd* gradient) {
  const int samples = contact_->sampleCount();
  double energy = 0.0;
  int last_touching = -1;
  for (int s = 0; s < samples; ++s) {
    sample_q_[s] = samplePosition(X, p, R, s);
    energy += contact_->sampleEnergy(s, sample_q_[s], &sample_force_[s], nullptr);
    touching_[s] = sample_force_[s].squaredNorm() > 0.0;
    if (touching_[s]) last_touching = s;
  }
  if (!gradient || last_touching < 0) return energy;
  // Backward pass. Before segment j, (F, M) sum the sample forces beyond node j + 1 and their
  // moments about it; perturbing x_j moves those rigidly with the end frame, (v, w) =
  // D_x_tipTwist(x_j) dx_j in frame j, and a sample at fraction t of segment j by
  // R_j t D_x_tipPosition(t x_j) dx_j. dE/dx = -(work of the forces) per unit dx.
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  int s = last_touching;
  for (int j = contact_->sampleSegment(last_touching); j >= 0; --j) {
    const Eigen::Vector3d x = X.segment<3>(3 * j);
    if (force.squaredNorm() > 0.0) {
      Eigen::Matrix<double, 6, 1> wrench_end;
      wrench_end << R[j].transpose() * force, R[j].transpose() * moment;
      gradient->segment<3>(3 * j) -= D_x_tipTwist(x).transpose() * wrench_end;
    }
    moment += (p[j + 1] - p[j]).cross(force);  // now about node j
    for (; s >= 0 && contact_->sampleSegment(s) == j; --s) {
      if (!touching_[s]) continue;
      const double t = contact_->sampleFraction(s);
      const Eigen::Matrix3d D_x_position = t * D_x_tipTwist(Eigen::Vector3d(t * x)).topRows<3>();
      gradient->segment<3>(3 * j) -= D_x_position.transpose() * (R[j].transpose() * sample_force_[s]);
      force += sample_force_[s];
      moment += (sample_q_[s] - p[j]).cross(sample_force_[s]);
    }
  }
  return energy;
}

void DiscreteBackbone::addContactHessian() {
  // H += J_s^T K_s J_s over the touching samples, J_s = d q_s / dX (3 x 3N, zero beyond the
  // sample's segment): R_i (Dv_i - [q_s - p_{i+1}]x_i Dw_i) for i before it, R_j t Dv(t x_j)
  // for its own segment j (in Base: [a]x R = R [R^T a]x).
  forwardPass(x_, 0, p_node_, R_node_);
  contactEnergy(x_, p_node_, R_node_, nullptr);
  touching_at_refresh_ = touching_;
  for (int j = 0; j < segments_; ++j) segment_twist_[j] = D_x_tipTwist(x_.segment<3>(3 * j));
  Eigen::Matrix3d stiffness;
  for (int s = 0; s < contact_->sampleCount(); ++s) {
    contact_->sampleEnergy(s, sample_q_[s], nullptr, &stiffness);
    if (stiffness.squaredNorm() == 0.0) continue;
    const int j = contact_->sampleSegment(s);
    const double t = contact_->sampleFraction(s);
    for (int i = 0; i < j; ++i) {
      const Eigen::Vector3d lever = sample_q_[s] - p_node_[i + 1];
      Eigen::Matrix3d lever_cross;
      lever_cross << 0, -lever.z(), lever.y(), lever.z(), 0, -lever.x(), -lever.y(), lever.x(), 0;
      sample_jacobian_.block<3, 3>(0, 3 * i) =
          R_node_[i] * segment_twist_[i].topRows<3>() - lever_cross * R_node_[i] * segment_twist_[i].bottomRows<3>();
    }
    sample_jacobian_.block<3, 3>(0, 3 * j) = t * R_node_[j] * D_x_tipTwist(Eigen::Vector3d(t * x_.segment<3>(3 * j))).topRows<3>();
    const int n = 3 * (j + 1);
    const Eigen::MatrixXd& J = sample_jacobian_;
    hessian_.topLeftCorner(n, n).noalias() += J.leftCols(n).transpose() * (stiffness * J.leftCols(n));
  }
}

void DiscreteBackbone::solveWithContact() {
  // A sample that comes into contact feels friction from the next solve on (its anchor and
  // normal force come from this one): solve again at once, a few times at most.
  for (int pass = 0; pass < 3; ++pass) {
    const int iterations = report_.iterations;
    report_.iterations = 0;
    solveGeneral();
    report_.iterations += iterations;
    forwardPass(x_, 0, p_node_, R_node_);
    for (int s = 0; s < contact_->sampleCount(); ++s) sample_q_[s] = samplePosition(x_, p_node_, R_node_, s);
    if (!contact_->update(sample_q_, alpha_, robot_.backbone.equilibrium_length_m)) break;
  }
}

double DiscreteBackbone::storedEnergy() {
  forwardPass(x_, 0, p_work_, R_work_);
  double energy = gravityPotential(p_work_);
  for (int j = 0; j < segments_; ++j) energy += segmentElastic(x_.segment<3>(3 * j), nullptr, nullptr);
  if (contact_) {
    for (int s = 0; s < contact_->sampleCount(); ++s) {
      energy += contact_->samplePenaltyEnergy(s, samplePosition(x_, p_work_, R_work_, s));
    }
  }
  return energy;
}

TipPose DiscreteBackbone::tipPose() const {
  TipPose pose;
  pose.p_BaseTip_Base = p_node_[segments_];
  pose.R_BaseTip = R_node_[segments_];
  return pose;
}

}  // namespace vine::sim
