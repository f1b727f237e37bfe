#pragma once
// Camera spin beta about the optical axis (Sec. IV-D.2) from the tip IMU's gravity.
//
// The IMU is rigid with the camera and reports the gravity direction g_Cam. With
// R_TipCam = Rz(beta) (Eq. 36), g_Cam = Rz(beta)^T g_Tip, so the image-plane angle of
// gravity is that of g_Tip minus beta:
//
//     atan2(g_Cam,y, g_Cam,x) = atan2(g_Tip,y, g_Tip,x) - beta.
//
// Eq. 50 (baseline) takes g_Tip as constant, equal to g_Cam0 measured at calibration (the
// straight robot, where beta = 0 by definition):
//
//     beta_50 = atan2(g0_y, g0_x) - atan2(g_y, g_x).
//
// The paper prints the two terms the other way round; with Eq. 36's sign (which Eq. 51
// shares) that would return -beta. tests/servo/spin_test.cpp checks the sign against a
// camera turned by Eq. 36. Eq. 50 is exact only while the robot is straight: bending turns
// the tip and with it g_Tip (a 60 degree bend toward a diagonal with a horizontal base gives
// an 18 degree false beta).
//
// Model-aided (DESIGN.md section 3): gravity in the base frame is fixed,
// g_Base = R_BaseTip(q_cal) g_Cam0 (beta = 0 at calibration); predict
//
//     g_Tip = R_BaseTip(q)^T g_Base      (libvine kinematics at the current alpha, pressures)
//     beta  = atan2(g_Tip,y, g_Tip,x) - atan2(g_Cam,y, g_Cam,x).
//
// Bend-checked (the default, spin.estimator: bend_checked): the model's bend may be wrong (parameters, gravity
// droop, saturation, hysteresis: Fig. 19's model bends 31-49 deg where the robot bends
// 24-31 deg), and the model-aided beta is then worse than Eq. 50. The IMU tells without
// beta: a spin about the optical axis leaves gravity's z component unchanged, so
//
//     g_Cam,z = g_Tip,z                  (measured)  vs  (R_BaseTip(q)^T g_Base)_z (predicted)
//
// compare the optical axis's elevation from gravity as predicted with what is measured. The
// estimate scales the model's bend: R_k = rotation by k theta about the model's bending axis
// (R_BaseTip(q) = rotation by theta about (-sin phi, cos phi, 0)), g_Tip(k) = R_k^T g_Base, so
// k = 0 is Eq. 50 (the straight robot of the calibration) and k = 1 the model-aided estimate.
// Each sample solves g_Tip(k)_z = g_Cam,z for k (one Newton step from the current k, within
// [0, max_bend_scale]) and weighs it by the elevation's sensitivity (dg_z/dk)^2 (no
// information where the bend does not change the elevation: bending across gravity) in a
// recursive mean with forgetting; the k so filtered carries over those samples, and the model
// error it stands for changes slowly. beta = the spin between g_Tip(k) and g_Cam.
//
// Droop (opt-in, spin.bend_check_droop: true): the controller's model has no gravity, and a real (and the
// simulated) tube sags: its tip pitches down about the horizontal axis across the optical
// axis, h = z_Base x g_Base. That pitch moves the elevation but not beta (gravity stays in the
// plane of z and the image direction across h, so its image-plane angle is unchanged), so a
// sag read as too much bend (k > 1) turns beta the wrong way (the sweep's short robots: k 1.13
// while the robot grew, beta 9 deg off where model-aided was 4.5). The droop is modelled as a
// cantilever's, delta = c alpha^3 |z_Base x g_Base| (it grows with length cubed and with how
// horizontal the tip is), and c is estimated with k: x = (k, c), a 2x2 recursive least
// squares with the same forgetting, priors k = 1 and c = 0. Length decorrelates the two: k
// explains a residual that follows the bend, c one that follows alpha^3.
//
// Observability: when gravity is within `unobservable_cone_rad` of the optical axis (either
// way), its image-plane direction is noise; beta is then held at its last value and flagged.
#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace vine::servo {

/// Numbering as in vine_lcm::servo_status_t.beta_estimator.
enum class SpinEstimatorKind : std::uint8_t {
  kNone = 0,
  kEq50 = 1,
  kModelAided = 2,
  kBendChecked = 3,
};

struct SpinOptions {
  SpinEstimatorKind estimator = SpinEstimatorKind::kBendChecked;
  double unobservable_cone_rad = 0.17453292519943295;  // 10 deg
  double imu_timeout_s = 0.5;  // older IMU data: beta held and flagged
  // Bend-checked only:
  double bend_scale_forgetting = 0.995;  // per IMU sample (100 Hz: a memory of ~2 s)
  double max_bend_scale = 1.5;           // k in [0, this]
  double bend_scale_prior_weight = 0.002; // the prior k = 1's weight, in (dg_z/dk)^2 units
  bool bend_check_droop = false;          // also estimate the droop coefficient c (above; opt-in)
  double max_droop_rad = 0.5235987755982988;  // |c| <= this (30 deg at full length, horizontal)
  double droop_prior_weight = 0.002;      // the prior c = 0's weight, in (dg_z/dc)^2 units

  /// Throws vine::InvalidInput naming the field ("spin.unobservable_cone_deg").
  void validate() const;
};

/// Gravity at calibration: the camera-frame direction and the base-frame one it implies.
struct GravityReference {
  Eigen::Vector3d g_Cam0 = Eigen::Vector3d::UnitY();  // unit, camera frame, beta = 0
  Eigen::Vector3d g_Base = Eigen::Vector3d::UnitY();  // R_BaseTip(q_cal) g_Cam0
};

/// The reference from a calibration-time IMU reading (any length) and R_BaseTip(q_cal).
GravityReference gravityReferenceAt(const Eigen::Matrix3d& R_BaseTip_calibration,
                                    const Eigen::Vector3d& gravity_Cam);

/// beta = atan2(g_Tip,y, g_Tip,x) - atan2(g_Cam,y, g_Cam,x): the spin that turns the
/// predicted tip-frame gravity into the measured one; wrapped to (-pi, pi].
double betaFromPredictedGravity(const Eigen::Vector3d& predicted_Tip,
                                const Eigen::Vector3d& gravity_Cam);

/// g_Tip = R_BaseTip^T g_Base.
Eigen::Vector3d predictedGravityTip(const Eigen::Vector3d& g_Base,
                                    const Eigen::Matrix3d& R_BaseTip);

/// Eq. 50 with Eq. 36's sign (above); result wrapped to (-pi, pi].
double eq50BetaRad(const Eigen::Vector3d& g_Cam0, const Eigen::Vector3d& gravity_Cam);

/// The model-aided estimate (above); result wrapped to (-pi, pi].
double modelAidedBetaRad(const Eigen::Vector3d& g_Base, const Eigen::Matrix3d& R_BaseTip,
                         const Eigen::Vector3d& gravity_Cam);

/// The model's rotation with its bend scaled by k: the same axis, k times the angle.
Eigen::Matrix3d scaledBend(const Eigen::Matrix3d& R_BaseTip, double k);

/// The optical axis's elevation above the horizontal [rad] from a gravity direction in the
/// camera (or tip) frame, asin(-g_z / |g|): beta-free.
double opticalAxisElevationRad(const Eigen::Vector3d& g);

/// True if `g` is more than `cone_rad` away from both directions of the optical axis.
bool gravityObservable(const Eigen::Vector3d& g, double cone_rad);

struct SpinEstimate {
  double beta_rad = 0.0;
  SpinEstimatorKind estimator = SpinEstimatorKind::kNone;
  bool observable = false;  // this update's gravity was usable
  bool held = true;         // beta is a previous value (unobservable, stale or no reference)
  double bend_scale = 1.0;  // bend-checked: k (0: Eq. 50, 1: model-aided)
  double droop_coefficient_rad = 0.0;   // bend-checked with droop: c (delta = c alpha^3 |z x g|)
  double elevation_residual_rad = 0.0;  // measured - model-predicted optical-axis elevation
};

/// Holds the reference and the last beta; one update per IMU sample.
class SpinEstimator {
 public:
  explicit SpinEstimator(const SpinOptions& options = {});

  void setReference(const GravityReference& reference);
  bool hasReference() const { return has_reference_; }
  const GravityReference& reference() const { return reference_; }

  /// Re-estimates beta from one IMU reading and the current R_BaseTip (model-aided and
  /// bend-checked) at growth alpha (the droop's length; bend-checked with droop only).
  const SpinEstimate& update(const Eigen::Vector3d& gravity_Cam,
                             const Eigen::Matrix3d& R_BaseTip, double alpha = 1.0);

  /// Marks beta as held (no fresh IMU data) without changing it.
  void hold();

  const SpinEstimate& estimate() const { return estimate_; }

 private:
  SpinOptions options_;
  Eigen::Vector3d predictedGravity(const Eigen::Vector3d& gravity_Cam,
                                   const Eigen::Matrix3d& R_BaseTip, double alpha);
  void updateBendScale(const Eigen::Vector3d& gravity_Cam, const Eigen::Matrix3d& R_BaseTip,
                       double alpha);
  void updateBendScaleAndDroop(const Eigen::Vector3d& gravity_Cam,
                               const Eigen::Matrix3d& R_BaseTip, double alpha);

  GravityReference reference_;
  bool has_reference_ = false;
  SpinEstimate estimate_;
  Eigen::Matrix2d bend_information_ = Eigen::Matrix2d::Zero();  // forgotten sum of J^T J, x = (k, c)
};

/// g_Tip for the model's bend scaled by k and the tip pitched down by the droop
/// delta = droop_coefficient_rad alpha^3 |z_Base x g_Base| (see the header's comment).
Eigen::Vector3d predictedGravityBentAndDrooped(const Eigen::Vector3d& g_Base,
                                               const Eigen::Matrix3d& R_BaseTip, double k,
                                               double droop_coefficient_rad, double alpha);

/// The estimators SpinEstimators runs, in its order (spin_estimates_t.beta_rad's), named as
/// servo.yaml's spin.estimator.
inline constexpr std::array<const char*, 3> kSpinEstimatorNames = {"eq50", "model_aided", "bend_checked"};

/// Every estimator on the same IMU samples and reference. The one in use
/// (SpinOptions::estimator) drives the loop; the others run beside it, so that a run tells
/// which would have done best on this robot (VINE_SPIN_ESTIMATES, `vine evaluate`). About
/// 0.5 us per IMU sample, 1.4 times bend-checked alone (bench/servo_bench.cpp, BM_SpinUpdate*).
class SpinEstimators {
 public:
  static constexpr int kCount = static_cast<int>(kSpinEstimatorNames.size());

  explicit SpinEstimators(const SpinOptions& options = {});

  void setReference(const GravityReference& reference);
  bool hasReference() const { return estimators_[0].hasReference(); }
  void update(const Eigen::Vector3d& gravity_Cam, const Eigen::Matrix3d& R_BaseTip, double alpha = 1.0);
  void hold();

  /// The estimate in use: options.estimator's (kNone: beta 0, always held).
  const SpinEstimate& inUse() const;
  /// Each estimator's estimate, index kindIndex(kind).
  std::array<SpinEstimate, kCount> all() const;
  /// 0 for Eq. 50, 1 model-aided, 2 bend-checked (kind must not be kNone).
  static int kindIndex(SpinEstimatorKind kind);

 private:
  SpinEstimatorKind in_use_;
  std::array<SpinEstimator, kCount> estimators_;
  SpinEstimate none_;
};

}  // namespace vine::servo
