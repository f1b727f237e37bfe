#pragma once
// The pieces of the calibration (vine/calibration.hpp) that its files share, one concern a
// file: the internal parameter vector and its physical values (parameters.cpp), what is held
// (gauges.cpp), the residual (residual.hpp), the start of the fit (initialisation.cpp), the
// identifiability and covariance (identifiability.cpp), the result and its warnings
// (result.cpp) and the synthetic data (synthetic_data.cpp); calibration.cpp builds and
// solves the problem. Not installed: libvine's own.
#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vine/calibration.hpp"

namespace vine::calibration_internal {

// ---- The internal parameter vector (one Ceres block of 18) ----
//
// Every entry is dimensionless or in radians and O(1), so every Jacobian column has the
// scale of the robot's length in metres: the problem is well conditioned and a relative
// singular value of the Jacobian means the same for every parameter (the rank test below).
// l_i_eq enters as the ratio l_i_eq / l_eq, so that the box bound (0, 1) keeps every sPAM
// contracting (l_i_eq < l_eq, RobotParameters::validate()).
namespace slot {
constexpr int kLength = 0;           // l_eq / l_eq0
constexpr int kSpamLength = 1;       // + i: l_i_eq / l_eq
constexpr int kSpamStiffness = 4;    // + i: k_i / k_i0
constexpr int kAxialStiffness = 7;   // K / K0 (the stiffness gauge)
constexpr int kBendingStiffness = 8; // kappa / kappa0
constexpr int kAngle = 9;            // + i: psi_i [rad]
constexpr int kRobotEnd = 12;
constexpr int kRotation = 12;        // + a: w [rad], R_TrackerBase = R0_TrackerBase exp([w]x)
constexpr int kTranslation = 15;     // + a: p_TrackerBase_Tracker / l_eq0
constexpr int kCount = 18;
}  // namespace slot

using Internal = std::array<double, slot::kCount>;
template <typename T>
using SlotVector = Eigen::Matrix<T, slot::kCount, 1>;

// Names of the physical values, slot by slot (RobotParameters fields; JSON keys).
extern const std::array<std::string, slot::kCount> kSlotNames;

// The constants that turn the internal vector into physical values.
struct Scales {
  double half_diameter_m = 0.0;  // c (measured, not fitted)
  double length_m = 0.0;         // l_eq0
  std::array<double, kNumSpams> spam_stiffness{};
  double axial_stiffness = 0.0, bending_stiffness = 0.0;
  Eigen::Matrix3d R0_TrackerBase = Eigen::Matrix3d::Identity();
};

Scales scalesOf(const RobotParameters& robot, const RigidTransform& base_in_tracker);

// The physical values in slot order: l_eq, l_i_eq, k_i, K, kappa [SI], psi_i, w [rad],
// p_TrackerBase_Tracker [m]. The one place that knows the parameterisation: the residual, the
// fitted robot and the covariance transform (by Jets) all go through it.
template <typename T>
SlotVector<T> physicalFromInternal(const T* q, const Scales& s) {
  SlotVector<T> v;
  v[slot::kLength] = q[slot::kLength] * s.length_m;
  for (int i = 0; i < kNumSpams; ++i) {
    v[slot::kSpamLength + i] = q[slot::kSpamLength + i] * v[slot::kLength];
    v[slot::kSpamStiffness + i] = q[slot::kSpamStiffness + i] * s.spam_stiffness[i];
    v[slot::kAngle + i] = q[slot::kAngle + i];
  }
  v[slot::kAxialStiffness] = q[slot::kAxialStiffness] * s.axial_stiffness;
  v[slot::kBendingStiffness] = q[slot::kBendingStiffness] * s.bending_stiffness;
  for (int a = 0; a < 3; ++a) {
    v[slot::kRotation + a] = q[slot::kRotation + a];
    v[slot::kTranslation + a] = q[slot::kTranslation + a] * s.length_m;
  }
  return v;
}

Internal internalFromPhysical(const RobotParameters& robot, const RigidTransform& base_in_tracker,
                              const Scales& s);
RobotParameters robotFromInternal(const Internal& q, const Scales& s, RobotParameters robot);
Eigen::Matrix3d rotationFromAngleAxis(const double* w);
RigidTransform transformFromInternal(const Internal& q, const Scales& s);
// D_internal_physical: the 18x18 Jacobian of the physical values in the internal ones (Jets).
Eigen::Matrix<double, slot::kCount, slot::kCount> D_internal_physical(const Internal& q, const Scales& s);

// ---- What is held (gauges.cpp) ----

struct HeldSlot {
  int slot;
  std::string reason;
};

std::vector<HeldSlot> heldSlots(const CalibrationOptions& o);
std::vector<int> freeSlots(const std::vector<HeldSlot>& held);

// ---- The Ceres problem (calibration.cpp) ----

struct Bound {
  int slot;
  double lower, upper;
};

// Everything the residuals point to lives here, declared before (so destroyed after) the
// ceres::Problem that refers to it.
struct CalibrationProblem {
  std::unique_ptr<ceres::LossFunction> loss;
  Internal q{};
  Scales scales;
  std::vector<Bound> bounds;
  ceres::Problem problem;

  CalibrationProblem()
      : problem([] {
          ceres::Problem::Options options;
          options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
          return options;
        }()) {}
};

// ---- Initialisation (initialisation.cpp) ----

std::vector<Eigen::Vector3d> predictedBaseTips(const RobotParameters& robot, const std::vector<TipSample>& samples,
                                               const std::vector<std::size_t>& indices);
RigidTransform registrationOf(const RobotParameters& robot, const std::vector<TipSample>& samples,
                              const std::vector<std::size_t>& indices);
CalibrationInitialisation initialise(const RobotParameters& initial, const std::vector<TipSample>& samples,
                                     const std::vector<std::size_t>& fit, const CalibrationOptions& o);
std::vector<RobotParameters> anglesFromTrialCircle(const RobotParameters& robot, const std::vector<TipSample>& samples,
                                                   const std::vector<std::size_t>& fit);
double registrationRms(const RobotParameters& robot, const RigidTransform& base_in_tracker,
                       const std::vector<TipSample>& samples, const std::vector<std::size_t>& fit);

// ---- Identifiability and covariance (identifiability.cpp) ----

struct Identifiability {
  std::vector<Eigen::VectorXd> null_directions;  // over the 18 slots, unit norm
  std::vector<double> relative_singular_values;  // of each null direction
};

Identifiability analyseJacobian(CalibrationProblem& p, const std::vector<int>& free);
/// The warning naming an unidentified direction's slots.
std::string describeDirection(const Eigen::VectorXd& direction, double relative_singular_value);
std::array<bool, slot::kCount> unreliableValues(const Identifiability& id, const std::vector<int>& at_bound,
                                                const Eigen::Matrix<double, 18, 18>& D);
std::vector<int> slotsAtBound(const CalibrationProblem& p, const std::vector<int>& free);
std::optional<SlotVector<double>> physicalVariances(CalibrationProblem& p, const Identifiability& id,
                                                    double variance_scale);

// ---- The result (result.cpp) ----

std::vector<Eigen::Vector3d> predictedTrackerTips(const RobotParameters& robot, const RigidTransform& base_in_tracker,
                                                  const std::vector<TipSample>& samples);
std::vector<std::string> limitWarnings(const RobotLimits& limits, const std::vector<TipSample>& samples);
void summariseErrors(CalibrationResult& r, const std::vector<TipSample>& samples);
void fillEstimates(CalibrationResult& r, const CalibrationProblem& p, const std::vector<int>& free,
                   const std::vector<HeldSlot>& held, const std::optional<SlotVector<double>>& variances,
                   const std::array<bool, slot::kCount>& unreliable);
void addDiagnostics(CalibrationResult& r, const Identifiability& id, const std::vector<int>& at_bound,
                    bool covariance_ok, const CalibrationOptions& o);

}  // namespace vine::calibration_internal
