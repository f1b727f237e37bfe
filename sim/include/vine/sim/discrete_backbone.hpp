#pragma once
// The true robot's shape: the paper's discretised backbone (Sec. III-B, Eqs. 10-12) loaded by
// gravity, found by minimising potential energy (warm-started Newton).
//
// Model. The backbone is cut into N segments; segment j is a short constant-curvature arc
// with its own coordinates x_j = (l_j, u_j, v_j) in the frame at its start (the end frame of
// segment j - 1), exactly libvine's arc coordinates (u = theta cos phi, v = theta sin phi).
// Segment j carries 1/N of every spring, with the paper's discrete scaling (Eqs. 10-12)
// and the growth scaling (Eqs. 21-23):
//
//   K^(N) = N K / alpha,  kappa^(N) = N kappa / alpha,  K_i^(N) = N k_i p_i / alpha,
//   l_eq^(N) = alpha l_eq / N,  l_i_eq^(N) = alpha l_i_eq / N,
//
// and sPAM i's piece in segment j has length a_i . x_j (Eq. 7 per segment), so
//
//   E_el(x_j) = 1/2 K^(N) (l_j - l_eq^(N))^2 + 1/2 kappa^(N) (u_j^2 + v_j^2)
//             + sum_i psi_i(a_i . x_j - l_i_eq^(N)),      psi_i(e) = 1/2 K_i^(N) e^2
//
// (or the saturating, tension-only psi of SpamForceParameters). The torsion spring on the
// angle theta_j is 1/2 N kappa/alpha theta_j^2: summed over N equal segments it is
// 1/2 kappa/alpha theta^2, the continuous spring. Gravity adds
//
//   U_g = - sum_k m_k g_Base . p_k,   k = 1..N (segment ends),
//
// with each segment's mass (mass per length * alpha l_eq / N) split between its two ends,
// and the tip (camera) mass at node N. The shape minimises E(X) = sum_j E_el(x_j) + U_g(X).
//
// Without gravity every segment sees the same load, so every x_j equals the minimiser of
// E_el, which for linear sPAMs is libvine's x / N (substitute x_j = y / N: E_el = E(y) / N);
// N equal arcs in the same bending plane make one arc of coordinates x, so the discretised
// robot is exactly libvine's kinematics (a test). With gravity the segments differ and the
// robot sags, most near the base, where the moment is largest: curvature is not constant.
//
// Gradient (analytic). Perturbing x_j moves node j by R_{j-1} v and turns everything beyond
// by R_{j-1} w, where (v, w) = D_x_tipTwist(x_j) dx_j (libvine), so
//
//   dU_g/dx_j = -D_x_tipTwist(x_j)^T [R_{j-1}^T F_j ; R_{j-1}^T M_j],
//   F_j = sum_{k>=j} m_k g,   M_j = sum_{k>=j} (p_k - p_j) x m_k g.
//
// Hessian: the elastic part exactly (3x3 blocks); the gravity part by forward differences of
// the analytic gradient, cached and refreshed only when Newton's progress slows (modified
// Newton), because consecutive solves (1 ms apart) barely differ.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "vine/kinematics.hpp"
#include "vine/sim/contact.hpp"
#include "vine/sim/scenario.hpp"

namespace vine::sim {

/// Loads on the backbone for one solve.
struct BackboneLoad {
  Eigen::Vector3d gravity_Base_mps2 = Eigen::Vector3d::Zero();
  double backbone_kg_per_m = 0.0;  // per metre of everted length alpha l_eq
  double tip_kg = 0.0;
};

struct ShapeSolveReport {
  int iterations = 0;
  int hessian_updates = 0;
  double gradient_norm = 0.0;  // max |dE/dx| at the end [N or N m]
  bool converged = false;
};

class DiscreteBackbone {
 public:
  /// `saturation` switches the saturating, tension-only sPAM law on.
  DiscreteBackbone(const RobotParameters& robot, const RobotPhysics& physics, bool saturation);

  /// Minimises the potential energy at growth alpha and sPAM pressures (those that set
  /// K_i = k_i p_i), warm-started from the last solution (scaled by the change of alpha);
  /// returns at once (0 iterations) if nothing changed since a converged solve.
  const ShapeSolveReport& solve(double alpha, const Pressures& pressures_kpa,
                                const BackboneLoad& load);

  /// Forces the general N-segment Newton even without gravity (tests of the solver).
  void setAlwaysGeneral(bool always_general) { always_general_ = always_general; }

  /// Contact with the scene (contact.hpp): its penalty and friction join the potential, the
  /// solve always takes the general Newton, and growth moves its state with the material.
  void setContact(const BackboneContact& contact);
  const BackboneContact* contact() const { return contact_ ? &*contact_ : nullptr; }
  /// Elastic + gravity + contact penalty energy of the current shape [J] (friction, which
  /// dissipates, excluded).
  double storedEnergy();

  int segments() const { return segments_; }
  /// x_j stacked: (l_1, u_1, v_1, l_2, ...).
  const Eigen::VectorXd& coordinates() const { return x_; }
  const std::vector<Eigen::Vector3d>& p_BaseNode_Base() const { return p_node_; }  // N + 1
  const std::vector<Eigen::Matrix3d>& R_BaseNode() const { return R_node_; }        // N + 1
  TipPose tipPose() const;
  const ShapeSolveReport& report() const { return report_; }

  // ---- for tests: the potential and its analytic gradient under the last set loads ----
  /// Sets alpha, pressures and loads without solving.
  void setConditions(double alpha, const Pressures& pressures_kpa, const BackboneLoad& load);
  /// E(X) and dE/dX at arbitrary stacked coordinates X.
  double energyAndGradient(const Eigen::VectorXd& X, Eigen::VectorXd& gradient);

 private:
  struct SpamSegment {
    Eigen::Vector3d a;         // l_i = a . x (Eq. 7)
    double stiffness = 0.0;    // K_i^(N)
    double rest_length = 0.0;  // l_i_eq^(N)
    double max_tension = 0.0;  // saturation T_max (0: linear)
  };

  /// E_el of one segment (0 unless with_energy), its gradient and Hessian (either may be null).
  double segmentElastic(const Eigen::Vector3d& x, Eigen::Vector3d* gradient,
                        Eigen::Matrix3d* hessian, bool with_energy = true) const;
  void forwardPass(const Eigen::VectorXd& X, int first_segment, std::vector<Eigen::Vector3d>& p,
                   std::vector<Eigen::Matrix3d>& R) const;
  double gravityPotential(const std::vector<Eigen::Vector3d>& p) const;
  void addGravityGradient(const Eigen::VectorXd& X, const std::vector<Eigen::Vector3d>& p,
                          const std::vector<Eigen::Matrix3d>& R, Eigen::VectorXd& gradient);
  double totalEnergy(const Eigen::VectorXd& X, Eigen::VectorXd* gradient, bool with_energy = true);
  bool gravityActive() const;
  void solveUniform();
  void solveGeneral();
  void refreshHessian();
  void lineSearch(double slope);
  bool unchangedSinceLastSolve(double alpha, const Pressures& pressures_kpa, const BackboneLoad& load) const;
  // Contact (contact.hpp): sample positions, their forces' generalised gradient (a backward
  // pass like gravity's), and the Gauss-Newton Hessian J^T K J of each touching sample.
  Eigen::Vector3d samplePosition(const Eigen::VectorXd& X, const std::vector<Eigen::Vector3d>& p,
                                 const std::vector<Eigen::Matrix3d>& R, int s) const;
  double contactEnergy(const Eigen::VectorXd& X, const std::vector<Eigen::Vector3d>& p,
                       const std::vector<Eigen::Matrix3d>& R, Eigen::VectorXd* gradient);
  void addContactHessian();
  void solveWithContact();

  RobotParameters robot_;
  int segments_;
  SolverParameters solver_;
  bool saturation_;
  double max_tension_per_kpa_n_;
  bool always_general_ = false;

  // Conditions of the current solve.
  double alpha_ = 0.0;
  Pressures pressures_kpa_ = Pressures::Constant(-1.0);
  BackboneLoad load_;
  double axial_stiffness_ = 0.0, bending_stiffness_ = 0.0, rest_length_ = 0.0;
  std::array<SpamSegment, kNumSpams> spam_{};
  Eigen::Vector3d gravity_Base_ = Eigen::Vector3d::Zero();
  std::vector<double> node_mass_;  // N + 1 (node 0 at the fixed base carries no potential)

  // State and work buffers (sized once: no allocation while solving).
  Eigen::VectorXd x_, trial_x_, gradient_, trial_gradient_, direction_, fd_gradient_;
  Eigen::MatrixXd hessian_;
  Eigen::LDLT<Eigen::MatrixXd> factor_;
  bool factor_valid_ = false;
  std::vector<Eigen::Vector3d> p_node_, p_work_;
  std::vector<Eigen::Matrix3d> R_node_, R_work_;
  ShapeSolveReport report_;

  std::optional<BackboneContact> contact_;
  std::vector<Eigen::Vector3d> sample_q_, sample_force_;
  std::vector<char> touching_, touching_at_refresh_;  // samples with contact forces
  Eigen::MatrixXd sample_jacobian_;                    // 3 x 3N
  std::vector<Eigen::Matrix<double, 6, 3>> segment_twist_;
};

}  // namespace vine::sim
