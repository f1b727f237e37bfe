#pragma once
// Calibration of the robot model from measured tip positions (paper Sec. V-A), with Ceres.
//
// Measurement model. Sample j commands growth alpha_j and sPAM pressures p_j and measures the
// tip in the tracker frame. With theta the robot parameters and (R_TrackerBase,
// p_TrackerBase_Tracker) the rigid transform that maps base-frame points into the tracker:
//
//     x_tracker_j = R_TrackerBase * p_BaseTip_Base(theta; alpha_j, p_j) + p_TrackerBase_Tracker
//
// where p_BaseTip_Base is the reduced equilibrium (Eqs. 7, 13, 14, 21-26: one 3x3 solve,
// reduced_equilibrium.hpp) followed by the constant-curvature tip position (Eq. 15 in the
// form of DESIGN.md section 2). The fit minimises
//
//     1/2 sum_j rho(|(x_tracker_j(theta, T) - x_measured_j) / sigma|^2)
//
// (rho: the robust loss; sigma = --noise-m when known, else 1 m) over the backbone and sPAM
// equilibrium lengths l_eq, l_i_eq, the spring factors k_i (Eq. 3), K, kappa, the sPAM
// angles psi_i and the transform. The residual is templated on the scalar, so Ceres
// differentiates it exactly (Jets through solveArcCoordinates and
// tipPositionFromArcCoordinates).
//
// Gauges (DESIGN.md section 2). (1) Scaling K, kappa and every k_i by one factor changes no
// equilibrium (H and b scale together), so K is held at the initial value: the fitted
// stiffnesses are relative to it. (2) Adding delta to every psi_i rotates every tip about
// base z by delta, which the registration undoes exactly (R_TrackerBase Rz(-delta)), so with
// registration psi_1 is held. Both are listed in CalibrationResult::fixed, with the
// diameter (measured geometry, not fitted). Any further direction the data cannot identify
// (a rank-deficient Jacobian, e.g. an sPAM never pressurised) is reported as a warning and
// the parameters it involves get no standard deviation.
//
// Start. The registration is the closed-form (Kabsch/Umeyama) alignment of the initial
// model's tips with the measured ones. The primary-direction trials of Sec. V-A (one sPAM at
// P, the others at 0: the tip bends exactly toward psi_i) give the angles: in the base frame
// directly; with registration as a second start, because the closed-form frame of a wrong
// model is tilted: the trial tips lie near a circle about the base axis, their central angles
// are psi_i - psi_1 in no frame at all, and of the circle's two orientations the one whose
// registration fits better is solved; the lower cost of the two fits wins
// (docs/calibration.md has the numbers).
//
// Std devs: ceres::Covariance (DENSE_SVD, unidentified directions dropped) of the internal
// parameters, mapped to the physical values, times the residual variance 2 cost / (3 N - p),
// or with the residuals whitened by a known noise_m.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "vine/kinematics.hpp"
#include "vine/robot_parameters.hpp"

namespace vine {

/// One measurement: the commanded joints and the measured tip in the tracker frame (or in the
/// base frame when the data are already registered).
struct TipSample {
  double alpha = 1.0;
  Pressures pressures_kpa = Pressures::Zero();
  Eigen::Vector3d x_tracker_m = Eigen::Vector3d::Zero();
};

/// Throws vine::InvalidInput naming the column ("p2_kpa: -1 is negative") if a joint value is
/// not finite, alpha <= 0, a pressure < 0, or the position is not finite.
void checkTipSample(const TipSample& sample);

/// The base frame in the tracker frame: x_tracker = R_TrackerBase * p_Base + p_TrackerBase_Tracker.
struct RigidTransform {
  Eigen::Matrix3d R_TrackerBase = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_TrackerBase_Tracker = Eigen::Vector3d::Zero();

  Eigen::Vector3d trackerFromBase(const Eigen::Vector3d& p_Base) const {
    return R_TrackerBase * p_Base + p_TrackerBase_Tracker;
  }
  Eigen::Vector3d baseFromTracker(const Eigen::Vector3d& x_Tracker) const {
    return R_TrackerBase.transpose() * (x_Tracker - p_TrackerBase_Tracker);
  }
};

/// Closed-form least-squares rigid alignment (Kabsch/Umeyama, no scale) of corresponding
/// points: the transform T minimising sum |T(p_Base[j]) - x_Tracker[j]|^2. Needs >= 3 points.
RigidTransform registerPointSets(const std::vector<Eigen::Vector3d>& p_Base,
                                 const std::vector<Eigen::Vector3d>& x_Tracker);

enum class RobustLoss { kNone, kHuber, kCauchy };

struct CalibrationOptions {
  bool register_tracker = true;  // false: data already in the base frame (--base-frame)
  bool fit_angles = true;        // false: psi_i held at the initial values (--fix-angles)
  bool fit_robot = true;         // false: registration alone, the robot held
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale_m = 0.01;    // where the robust loss leaves the quadratic (|residual|)
  std::optional<double> noise_m; // known 1-sigma noise per axis: whitens the residuals
  double holdout_fraction = 0.0; // in [0, 1): this share of samples is held out of the fit
  std::uint64_t holdout_seed = 1;
  int max_iterations = 200;

  /// Throws vine::InvalidInput naming the option ("loss_scale_m: must be ...").
  void validate() const;
};

/// A fitted value and its standard deviation (empty when the data cannot identify it).
struct ParameterEstimate {
  std::string name;  // the RobotParameters field, e.g. "spams[1].stiffness_per_kpa_n_per_m"
  double value = 0.0;
  std::optional<double> std_dev;
};

/// A value the fit held, and why (a gauge, an option, or measured geometry).
struct FixedParameter {
  std::string name;
  double value = 0.0;
  std::string reason;
};

/// Where the winning start of the optimisation began.
struct CalibrationInitialisation {
  RobotParameters robot;             // the initial robot, angles from trials where used
  RigidTransform base_in_tracker;    // its closed-form registration (identity: base frame)
  std::array<bool, kNumSpams> angle_from_trials{};  // psi_i of this start came from the trials
};

struct CalibrationResult {
  RobotParameters robot;                      // the fitted robot (limits, diameter as given)
  RigidTransform base_in_tracker;             // the fitted registration
  std::vector<ParameterEstimate> parameters;  // every fitted robot value, with std devs
  // Std devs of the registration: rotation as the components of delta in
  // R_TrackerBase exp([delta]x) (about base axes, rad), translation in the tracker frame.
  std::array<std::optional<double>, 3> rotation_std_rad{};
  std::array<std::optional<double>, 3> translation_std_m{};
  std::vector<FixedParameter> fixed;
  std::vector<std::string> warnings;
  CalibrationInitialisation initialisation;

  std::vector<std::size_t> fit_indices;      // samples used in the fit (input order)
  std::vector<std::size_t> holdout_indices;  // samples held out (--holdout)
  std::vector<double> errors_m;              // |predicted - measured| for every input sample
  std::vector<Eigen::Vector3d> predicted_x_tracker_m;  // for every input sample
  double mean_error_m = 0.0, median_error_m = 0.0, max_error_m = 0.0;  // over fit samples
  std::optional<double> holdout_mean_error_m;

  int free_parameters = 0;
  double residual_std_m = 0.0;  // sqrt(2 cost / (3 N - p)) in metres (robust cost)
  // Per-axis noise from the median error, which outliers barely move: median / 1.5382 (the
  // median of |n| for n ~ N(0, I_3)). Checked against a given noise_m.
  double noise_estimate_m = 0.0;
  int iterations = 0;
  std::string termination;      // Ceres' brief report
};

/// Fits the robot (and the registration unless options.register_tracker is false) to the
/// samples, starting from `initial` (validated; the diameter and limits are kept). Throws
/// vine::InvalidInput for bad input: an invalid robot or option, a bad sample ("sample 3:
/// p1_kpa: ..."), fewer samples than free parameters, or every sample at one pressure.
/// Throws std::runtime_error if the solver fails.
CalibrationResult calibrate(const RobotParameters& initial, const std::vector<TipSample>& samples,
                            const CalibrationOptions& options);

/// The number of parameters the fit adjusts under `options` (gauges and held values removed).
int freeParameterCount(const CalibrationOptions& options);

/// |predicted - measured| of each sample under a robot and registration.
std::vector<double> tipErrors(const RobotParameters& robot, const RigidTransform& base_in_tracker,
                              const std::vector<TipSample>& samples);

// ---- synthetic data (tests, benchmark, `vine calibrate synthesize`) ----

/// Deterministic across platforms: std::mt19937_64's bits (fixed by the standard) with the
/// project's uniform and Box-Muller (vine/random.hpp; the std:: distributions differ between
/// libraries). It keeps mt19937_64, not vine::RandomStream, because the shipped synthetic set
/// (data/calibration/) and the report's model-accuracy samples are drawn from its bits.
class SyntheticRandom {
 public:
  explicit SyntheticRandom(std::uint64_t seed) : engine_(seed) {}
  double uniform(double a, double b);  // [a, b)
  double normal();                     // standard normal
  Eigen::Vector3d unitVector();        // uniform on the sphere

 private:
  std::mt19937_64 engine_;
};

struct SyntheticDataOptions {
  int random_samples = 50;            // random pressure triples in [0, max_pressure_kpa]^3
  double primary_pressure_kpa = 0.0;  // > 0: append the three primary-direction trials
  double alpha = 1.0;                 // growth of every sample (the paper held 42 cm)
  double noise_m = 0.0;               // Gaussian tracker noise per axis (1 sigma)
  int outliers = 0;                   // random samples moved by outlier_min_m..outlier_max_m
  double outlier_min_m = 0.05, outlier_max_m = 0.15;
  std::uint64_t seed = 1;

  void validate(const RobotLimits& limits) const;  // throws vine::InvalidInput naming the field
};

struct SyntheticData {
  std::vector<TipSample> samples;               // measured (noise and outliers added)
  std::vector<Eigen::Vector3d> true_x_tracker_m;
  std::vector<std::size_t> outlier_indices;
};

SyntheticData synthesizeTipSamples(const RobotParameters& truth,
                                   const RigidTransform& base_in_tracker,
                                   const SyntheticDataOptions& options);

}  // namespace vine
