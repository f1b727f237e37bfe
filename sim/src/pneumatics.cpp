#include "vine/sim/pneumatics.hpp"

#include <algorithm>
#include <cmath>

#include "vine/demand.hpp"

namespace vine::sim {
namespace {

constexpr double kNormalPressureKpa = 101.325;  // P_n of the normal volume flow
constexpr double kLitre = 1e-3;                 // [m^3]
constexpr double kLaminarRatio = 0.999;         // phi is linear in 1 - b above this ratio

}  // namespace

Pneumatics::Pneumatics(const PneumaticParameters& parameters, double equilibrium_length_m)
    : parameters_(parameters) {
  VINE_DEMAND(equilibrium_length_m > 0.0);
  const double supply_abs = parameters.supply_kpa + parameters.atmosphere_kpa;
  for (int c = 0; c < kNumChambers; ++c) {
    const ChamberParameters& p = c == kMainTube ? parameters.main_tube : parameters.spam;
    Chamber& chamber = chambers_[c];
    chamber.dead_volume_m3 = p.dead_volume_l * kLitre;
    chamber.volume_per_alpha_m3 = p.volume_per_length_l_per_m * kLitre * equilibrium_length_m;
    // Rated flow = C P_supply phi(P_atm / P_supply), fully open, supply to atmosphere.
    const double rated_m3n_per_s = p.valve_max_flow_nl_per_min * kLitre / 60.0;
    chamber.conductance = rated_m3n_per_s / (supply_abs * flowFunction(parameters.atmosphere_kpa / supply_abs));
    chamber.band_kpa = p.regulator_band_kpa;
  }
}

void Pneumatics::setPressures(const std::array<double, kNumChambers>& pressure_kpa) {
  for (int c = 0; c < kNumChambers; ++c) {
    VINE_DEMAND(std::isfinite(pressure_kpa[c]));
    pressure_kpa_[c] = std::clamp(pressure_kpa[c], 0.0, parameters_.supply_kpa);
  }
}

void Pneumatics::setValveOpenings(const std::array<double, kNumChambers>& openings) {
  for (int c = 0; c < kNumChambers; ++c) opening_[c] = std::clamp(openings[c], -1.0, 1.0);
  setpoint_mode_ = false;
}

void Pneumatics::setSetpoints(const std::array<double, kNumChambers>& setpoints_kpa) {
  setpoint_kpa_ = setpoints_kpa;
  setpoint_mode_ = true;
}

double Pneumatics::flowFunction(double b) const {
  const double b_cr = parameters_.critical_pressure_ratio;
  if (b <= b_cr) return 1.0;
  if (b >= 1.0) return 0.0;
  const auto subsonic = [b_cr](double ratio) {
    const double s = (ratio - b_cr) / (1.0 - b_cr);
    return std::sqrt(1.0 - s * s);
  };
  if (b > kLaminarRatio) return subsonic(kLaminarRatio) * (1.0 - b) / (1.0 - kLaminarRatio);
  return subsonic(b);
}

double Pneumatics::volume_m3(int chamber, double alpha) const {
  return chambers_[chamber].dead_volume_m3 + chambers_[chamber].volume_per_alpha_m3 * alpha;
}

double Pneumatics::inflow_m3n_per_s(int chamber, double opening, double pressure_kpa) const {
  const double atmosphere = parameters_.atmosphere_kpa;
  const double inside = pressure_kpa + atmosphere;
  const double outside = opening > 0.0 ? parameters_.supply_kpa + atmosphere : atmosphere;
  const double upstream = std::max(inside, outside), downstream = std::min(inside, outside);
  const double magnitude = std::abs(opening) * chambers_[chamber].conductance * upstream *
                           flowFunction(downstream / upstream);
  return outside > inside ? magnitude : -magnitude;
}

double Pneumatics::regulatorOpening(int chamber, double pressure_kpa) const {
  return std::clamp((setpoint_kpa_[chamber] - pressure_kpa) / chambers_[chamber].band_kpa, -1.0, 1.0);
}

void Pneumatics::step(double dt_s, double alpha, double alpha_rate_per_s) {
  const int substeps = std::max(1, static_cast<int>(std::ceil(dt_s / parameters_.substep_s - 1e-9)));
  const double h = dt_s / substeps;
  const double atmosphere = parameters_.atmosphere_kpa;
  for (int s = 0; s < substeps; ++s) {
    for (int c = 0; c < kNumChambers; ++c) {
      const double p = pressure_kpa_[c];
      const double u = setpoint_mode_ ? regulatorOpening(c, p) : opening_[c];
      const double volume = volume_m3(c, alpha);
      const double volume_rate = chambers_[c].volume_per_alpha_m3 * alpha_rate_per_s;
      const double dp_dt = (kNormalPressureKpa * inflow_m3n_per_s(c, u, p) - (p + atmosphere) * volume_rate) / volume;
      // Flow never overshoots its source: stay between atmosphere and supply.
      pressure_kpa_[c] = std::clamp(p + h * dp_dt, 0.0, parameters_.supply_kpa);
    }
  }
}

}  // namespace vine::sim
