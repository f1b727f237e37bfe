#pragma once
// Physical parameters of a vine robot (paper Sec. III-A, III-B), all at alpha = 1.
// SI units unless the name says otherwise; pressures are in kPa throughout Vine.
#include <array>
#include <string>

namespace vine {

inline constexpr int kNumSpams = 3;

struct BackboneParameters {
  double diameter_m = 0.048;                    // D_tube; c = D_tube / 2
  double equilibrium_length_m = 0.42;           // l_eq
  double axial_stiffness_n_per_m = 500.0;       // K
  double bending_stiffness_nm_per_rad = 0.045;  // kappa
};

struct SpamParameters {
  double angle_rad = 0.0;                 // psi_i, counterclockwise about base +z from +x
  double equilibrium_length_m = 0.357;    // l_i_eq  (< l_eq: an sPAM contracts)
  double stiffness_per_kpa_n_per_m = 15;  // k_i in K_i = k_i p_i (Eq. 3)
};

struct RobotLimits {
  double max_pressure_kpa = 13.8;   // sPAM set-points lie in [0, max_pressure_kpa]
  double main_tube_min_kpa = 6.9;   // main-tube regulation band
  double main_tube_max_kpa = 20.7;
  double alpha_min = 0.05;          // growth range (Eq. 32)
  double alpha_max = 1.0;
};

struct RobotParameters {
  BackboneParameters backbone;
  std::array<SpamParameters, kNumSpams> spams;
  RobotLimits limits;

  /// The paper-like default robot (42 cm, 4.8 cm backbone, sPAMs at 90/210/330 deg).
  static RobotParameters paperDefault();

  /// Throws vine::InvalidInput naming the offending key (e.g. "spams[2].equilibrium_length_m")
  /// if any stiffness or length is not finite and positive, an sPAM does not contract
  /// (l_i_eq >= l_eq), an angle is not finite, or the limits are inconsistent.
  void validate() const;
};

}  // namespace vine
