#pragma once
// Model accuracy after calibration (Sec. V-A, Fig. 13): the simulator's true robot (gravity,
// tip mass, its own parameters) is held at random pressure triples, an electromagnetic
// tracker measures its tip (in its own frame, with noise), and the same calibration as
// `vine calibrate` (vine::calibrate) fits the controller's model to the measurements. The
// tip errors before (the nominal model, registration fitted alone) and after are compared on
// the fitted samples and on fresh validation triples.
#include <cstdint>
#include <vector>

#include "vine/calibration.hpp"
#include "vine/sim/scenario.hpp"

namespace vine::experiments {

struct ModelAccuracyOptions {
  int random_triples = 50;           // Sec. V-A: 50 random pressure triples
  double primary_fraction = 0.5;     // primary-direction trials at this share of p_max (0: none)
  int validation_triples = 20;       // fresh triples, not fitted
  double noise_m = 0.002;            // tracker noise per axis (1 sigma)
  double settle_s = 2.0;             // hold each triple this long before measuring
  double alpha = 1.0;                // the paper held the robot at 42 cm
  std::uint64_t seed = 5;
};

struct ErrorStats {
  double mean_m = 0.0, max_m = 0.0;
};
ErrorStats errorStats(const std::vector<double>& errors_m);

struct ModelAccuracy {
  std::vector<TipSample> samples;             // fitted (tracker frame)
  std::vector<TipSample> validation;          // held out
  CalibrationResult before;                   // registration only, nominal robot
  CalibrationResult after;                    // robot and registration
  ErrorStats before_fit, after_fit, before_validation, after_validation;
  double robot_length_m = 0.0;                // nominal alpha l_eq
};

/// Measures the true robot of `scenario` (its truth, physics, base pose and effects) and
/// calibrates `scenario.robot` (the controller's model) to it.
ModelAccuracy measureModelAccuracy(const sim::Scenario& scenario, const ModelAccuracyOptions& options);

}  // namespace vine::experiments
