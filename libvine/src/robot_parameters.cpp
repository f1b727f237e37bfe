#include "vine/robot_parameters.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "vine/angles.hpp"
#include "vine/config_error.hpp"
#include "vine/number_text.hpp"

namespace vine {
namespace {

void requirePositive(double value, const std::string& key) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw ConfigError(key, "must be finite and > 0 (got " + formatNumber(value) + ")");
  }
}

void requireFinite(double value, const std::string& key) {
  if (!std::isfinite(value)) throw ConfigError(key, "must be finite");
}

}  // namespace

RobotParameters RobotParameters::paperDefault() {
  RobotParameters robot;
  const double angles_deg[kNumSpams] = {90.0, 210.0, 330.0};
  for (int i = 0; i < kNumSpams; ++i) robot.spams[i].angle_rad = angles_deg[i] * kPi / 180.0;
  return robot;
}

void RobotParameters::validate() const {
  requirePositive(backbone.diameter_m, "backbone.diameter_m");
  requirePositive(backbone.equilibrium_length_m, "backbone.equilibrium_length_m");
  requirePositive(backbone.axial_stiffness_n_per_m, "backbone.axial_stiffness_n_per_m");
  requirePositive(backbone.bending_stiffness_nm_per_rad, "backbone.bending_stiffness_nm_per_rad");
  for (int i = 0; i < kNumSpams; ++i) {
    const std::string prefix = "spams[" + std::to_string(i) + "].";
    requireFinite(spams[i].angle_rad, prefix + "angle_deg");
    requirePositive(spams[i].equilibrium_length_m, prefix + "equilibrium_length_m");
    requirePositive(spams[i].stiffness_per_kpa_n_per_m, prefix + "stiffness_per_kpa_n_per_m");
    if (spams[i].equilibrium_length_m >= backbone.equilibrium_length_m) {
      throw ConfigError(prefix + "equilibrium_length_m", "must be < backbone.equilibrium_length_m "
                         "(an sPAM contracts)");
    }
  }
  requirePositive(limits.max_pressure_kpa, "limits.max_pressure_kpa");
  requirePositive(limits.main_tube_min_kpa, "limits.main_tube_min_kpa");
  requirePositive(limits.main_tube_max_kpa, "limits.main_tube_max_kpa");
  if (limits.main_tube_max_kpa < limits.main_tube_min_kpa) {
    throw ConfigError("limits.main_tube_max_kpa", "must be >= limits.main_tube_min_kpa");
  }
  requirePositive(limits.alpha_min, "limits.alpha_min");
  requirePositive(limits.alpha_max, "limits.alpha_max");
  if (limits.alpha_max < limits.alpha_min) {
    throw ConfigError("limits.alpha_max", "must be >= limits.alpha_min");
  }
}

}  // namespace vine
