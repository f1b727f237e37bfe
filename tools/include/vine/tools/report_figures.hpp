#pragma once
// The PNG figures of `vine report`, one per experiment, drawn with vine::plot (plot/).
#include <string>
#include <vector>

#include "vine/experiments/closed_loop.hpp"
#include "vine/experiments/jacobian_consistency.hpp"
#include "vine/experiments/model_accuracy.hpp"
#include "vine/experiments/open_loop.hpp"
#include "vine/experiments/spin_run.hpp"
#include "vine/kinematics.hpp"

namespace vine::tools {

/// Fig. 12: tip positions (side view) coloured by the direction (Eq. 49) and magnitude
/// (Eq. 48) errors of each Jacobian.
void writeJacobianFigure(const experiments::JacobianConsistency& c, const std::string& path);

/// Fig. 14: curvature against pressure: the controller's model and the true robot (Eq. 52
/// exact), the growth trials' curvatures and their Eq. 52 fit.
struct CurvatureCurve {
  std::string label;
  KinematicsModel::CurvatureCoefficients k;
};
void writeCurvatureFigure(const std::vector<experiments::GrowthTrial>& trials,
                          const std::vector<CurvatureCurve>& curves, double p_max_kpa, const std::string& path);
/// The same figure from any measured curvatures (`vine calibrate curvature`), labelled `measured_label`.
void writeCurvatureFigure(const std::vector<CurvatureSample>& measured, const std::string& measured_label,
                          const std::vector<CurvatureCurve>& curves, double p_max_kpa, const std::string& path);

/// Fig. 15: tip deflection from the straight line against length, measured and predicted
/// (the constant-curvature fit); `measured_label` names where the tips come from.
void writeGrowthFigure(const std::vector<experiments::GrowthTrial>& trials, const std::string& path,
                       const std::string& measured_label = "simulated robot");

/// Fig. 16: magnitude and phase lag against frequency for each length.
struct BodeCurve {
  std::string label;
  std::vector<experiments::BodePoint> points;
  double cutoff_hz;
};
void writeBodeFigure(const std::vector<BodeCurve>& curves, const std::string& path);

/// Figs. 17, 19, 20: true angular error (with the 5% band of the step), chamber pressures
/// and the tip path (base z against base x and y) with the targets.
void writeClosedLoopFigure(const experiments::ClosedLoopRun& run, const std::vector<Eigen::Vector3d>& targets_Base,
                           const std::string& title, const std::string& path);

/// Sec. V-A: each sample's tip error before and after calibration (sorted).
void writeCalibrationFigure(const experiments::ModelAccuracy& m, const std::string& path);

/// Spin: true beta, Eq. 50 and the model-aided estimate; the bend angle.
void writeSpinFigure(const experiments::SpinRun& run, const std::string& path);

}  // namespace vine::tools
