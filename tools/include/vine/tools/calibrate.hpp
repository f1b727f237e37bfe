#pragma once
// The work of `vine calibrate` (Sec. V-A: robot model and tracker registration from measured
// tips), `vine calibrate curvature` (Eq. 52, Fig. 14), `vine calibrate growth` (curvature of
// growth trials at constant pressure, Fig. 15) and `vine calibrate synthesize` (the synthetic
// set in data/calibration/); apps/vine/calibrate_command.cpp holds their options. Every input
// is read and checked before anything is fitted or written; bad input throws
// vine::InvalidInput naming the file, line and column (or the command-line option).
// docs/calibration.md describes the files.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vine/calibration.hpp"
#include "vine/curvature_fit.hpp"
#include "vine/experiments/open_loop.hpp"

namespace vine::tools {

// ---- vine calibrate ----

struct CalibrateOptions {
  std::string robot_path, data_path, output_path;  // all three required
  std::string report_dir;                          // optional: tips.png, errors.png, calibration.json
  bool base_frame = false, fix_angles = false, registration_only = false;
  std::string loss = "huber";  // huber, cauchy or none
  double loss_scale_m = 0.01;
  double holdout = 0.0;
  std::uint64_t seed = 1;
  std::optional<double> noise_m;  // known tracker noise (1 sigma per axis)
  int max_iterations = 200;
};

/// Samples CSV (alpha,p1_kpa,p2_kpa,p3_kpa,x_m,y_m,z_m), every row checked (file:line: column).
std::vector<TipSample> readTipSamples(const std::string& path);

/// Fits the robot and the registration, writes output_path (and the report folder); returns
/// the JSON the command prints (calibration.json's content).
nlohmann::json runCalibrate(const CalibrateOptions& options);

// ---- vine calibrate curvature ----

struct CurvatureOptions {
  std::string data_path;   // CSV pressure_kpa,curvature_per_m
  std::string plot_path;   // optional .png (Fig. 14)
  std::string robot_path;  // optional: also the curve this robot file predicts
  int spam = 1;            // the sPAM (1..3) of the trials, for robot_path
};

std::vector<CurvatureSample> readCurvatureSamples(const std::string& path);
/// Fits Eq. 52; returns the JSON the command prints.
nlohmann::json runCurvature(const CurvatureOptions& options);

// ---- vine calibrate growth ----

struct GrowthOptions {
  std::string data_path;    // CSV pressure_kpa,length_m,x_m,y_m
  std::string output_path;  // optional CSV pressure_kpa,curvature_per_m
  std::string plot_path;    // optional .png (Fig. 15)
};

/// One trial per distinct pressure, in order of appearance (not yet fitted).
std::vector<experiments::GrowthTrial> readGrowthTrials(const std::string& path);
/// Fits each trial's curvature; returns the JSON the command prints.
nlohmann::json runGrowth(const GrowthOptions& options);

// ---- vine calibrate synthesize ----

struct SynthesizeCalibrationOptions {
  std::string robot_path, output_dir;
  SyntheticDataOptions data;
  RigidTransform base_in_tracker;  // identity: samples in the base frame
  std::vector<double> growth_pressures_kpa = {1.241, 3.827, 6.412, 8.998};  // 0.18 ... 1.305 psi
  int growth_spam = 1;
  double growth_step_m = 0.04;
  double growth_noise_m = 0.003;
};

/// R_TrackerBase from a rotation vector [deg] (zero: identity).
Eigen::Matrix3d rotationFromVectorDeg(const Eigen::Vector3d& rotation_vector_deg);

/// Writes samples.csv, growth_trials.csv and truth.json into output_dir.
void runSynthesizeCalibration(const SynthesizeCalibrationOptions& options);

}  // namespace vine::tools
