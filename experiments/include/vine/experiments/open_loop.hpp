#pragma once
// Open-loop experiments on the simulator's true robot: constant-pressure growth trials
// (Fig. 15, whose curvatures give Fig. 14's points) and the bending Bode sweep (Fig. 16).
#include <vector>

#include "vine/curvature_fit.hpp"
#include "vine/sim/discrete_backbone.hpp"
#include "vine/sim/scenario.hpp"

namespace vine::experiments {

/// Backbone length and signed curvature toward base +x of the discretised backbone: the sum
/// of the segments' bends u_j over their lengths (no wrap-around however far it curls).
struct BackboneBend {
  double length_m = 0.0;
  double curvature_per_m = 0.0;
};
BackboneBend backboneBend(const sim::DiscreteBackbone& backbone);

struct BodePoint {
  double frequency_hz = 0.0;
  double magnitude = 0.0;      // half peak-to-peak curvature / the static one (kappa_omega)
  double phase_lag_deg = 0.0;  // from a least-squares sinusoid
};

/// Static half peak-to-peak curvature: libvine's response of the true robot to the sweep's
/// extreme pressures (the reference that normalises the magnitudes).
double staticCurvatureAmplitude(const sim::Scenario& scenario);

/// Runs the scenario's sweep (its operator every `sample_period_s`) and measures each
/// frequency over all but its first cycle. Throws vine::InvalidInput without a sweep.
std::vector<BodePoint> measureBode(const sim::Scenario& scenario, double sample_period_s = 0.01);

/// Where the magnitude first drops below 1/sqrt(2), interpolated in log frequency (the
/// highest frequency if it never does).
double cutoffHz(const std::vector<BodePoint>& bode);

/// One growth trial at constant pressure in one sPAM (Fig. 15).
struct GrowthTrial {
  int spam_index = 0;  // the pressurised sPAM (0-based)
  double pressure_kpa = 0.0;
  std::vector<GrowthTrialPoint> points;  // true tip in the bending plane, every sample
  GrowthTrialFit fit;                    // the same fit as `vine calibrate growth`
};

/// Runs an open-loop growth scenario (one sPAM pressurised) and samples the true tip in the
/// plane of bending every `sample_period_s` once the robot grows.
GrowthTrial runGrowthTrial(const sim::Scenario& scenario, double sample_period_s = 0.2);

}  // namespace vine::experiments
