#pragma once
// Pneumatics of the true robot: three sPAM chambers and the main tube, each filled from a
// supply and vented to atmosphere through a flow-limited proportional valve (Sec. II-B).
//
// Chamber (isothermal ideal gas, absolute pressure P, volume V, normal volume flow Q in):
//
//   d(P V)/dt = P_n Q   =>   dP/dt = (P_n Q - P dV/dt) / V,
//
// with V = V_dead + a alpha l_eq growing with the everted length (so a longer robot bends
// more slowly, Fig. 16) and dV/dt = a l_eq d alpha/dt (growth draws air from the main tube).
//
// Valve opening u in [-1, 1] (valve_output_t): u > 0 connects the chamber to the supply,
// u < 0 to atmosphere, through a conductance |u| C. Flow through a conductance from P_up to
// P_down follows ISO 6358:
//
//   Q = |u| C P_up phi(P_down / P_up),   phi(b) = 1 for b <= b_cr (choked),
//   phi(b) = sqrt(1 - ((b - b_cr) / (1 - b_cr))^2) above it (linear in 1 - b near b = 1,
//   where the square root's slope is unbounded),
//
// and C is fixed by the valve's rated maximum flow (supply to atmosphere, fully open).
//
// Inputs: valve openings (what a valve controller drives), or pressure set-points, for
// open-loop use, held by a stiff proportional regulator (like the paper's pressure loop and
// regulators, Sec. II-B), u = clamp((p_set - p) / band, -1, 1) with a narrow band: large
// changes are limited by the valves' flow (the response slews at P_n Q_max / V, slower for
// a longer robot, and faster for small changes than for large ones, as the paper notes for
// Fig. 16), and the droop while growth enlarges a chamber is a few hundredths of a kPa.
// (An integral term was tried and dropped: it winds up while venting slows near
// atmospheric pressure, and the overshoot below the set-point bends the robot visibly.)
#include <array>

#include "vine/sim/scenario.hpp"

namespace vine::sim {

inline constexpr int kNumChambers = 4;   // sPAMs 1..3, then the main tube
inline constexpr int kMainTube = 3;

class Pneumatics {
 public:
  Pneumatics(const PneumaticParameters& parameters, double equilibrium_length_m);

  /// Gauge pressures [kPa] of the four chambers (also the initial state).
  const std::array<double, kNumChambers>& pressures_kpa() const { return pressure_kpa_; }
  void setPressures(const std::array<double, kNumChambers>& pressure_kpa);

  /// Valve openings in [-1, 1] (drive mode).
  void setValveOpenings(const std::array<double, kNumChambers>& openings);
  /// Pressure set-points [kPa gauge] held by the internal regulators (set-point mode).
  void setSetpoints(const std::array<double, kNumChambers>& setpoints_kpa);
  bool setpointMode() const { return setpoint_mode_; }

  /// Integrates over dt_s at growth alpha and growth rate alpha_rate (substeps inside).
  void step(double dt_s, double alpha, double alpha_rate_per_s);

  /// Chamber volume [m^3] at growth alpha.
  double volume_m3(int chamber, double alpha) const;
  /// Signed normal volume flow into a chamber [m^3/s at P_n] for opening u at gauge p.
  double inflow_m3n_per_s(int chamber, double opening, double pressure_kpa) const;

 private:
  struct Chamber {
    double dead_volume_m3;
    double volume_per_alpha_m3;  // a l_eq
    double conductance;          // C [m^3/s (normal) per kPa upstream]
    double band_kpa;
  };
  double flowFunction(double pressure_ratio) const;
  double regulatorOpening(int chamber, double pressure_kpa) const;

  PneumaticParameters parameters_;
  std::array<Chamber, kNumChambers> chambers_{};
  std::array<double, kNumChambers> pressure_kpa_{};
  std::array<double, kNumChambers> opening_{};
  std::array<double, kNumChambers> setpoint_kpa_{};
  bool setpoint_mode_ = true;
};

}  // namespace vine::sim
