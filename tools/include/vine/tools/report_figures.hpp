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

/// Fig. 16: magnitude (log-log) and phase lag against frequency for each length, the
/// cutoffs marked on the -3 dB line.
struct BodeCurve {
  std::string label;
  std::vector<experiments::BodePoint> points;
  double cutoff_hz;
};
void writeBodeFigure(const std::vector<BodeCurve>& curves, const std::string& path);

/// Figs. 17, 19, 20: true angular error (with the 5% band of the step) and chamber pressures
/// against time (left), the tip path's top and side views (base z against base x, y; right)
/// with the targets near it (one far beyond the path, as Fig. 17's lights, is named instead).
/// The targets near enough to a tip path to draw in its views (within the path's bounding box
/// grown by its diagonal, at least 0.1 m); the others would shrink the path to a dot (Fig. 17's
/// lights are 1.5 m away) and are named in `far` ("target 0 at base z 1.92 m, ..."). Also
/// used by `vine demo`'s tip path.
std::vector<Eigen::Vector3d> targetsInView(const std::vector<Eigen::Vector3d>& path_Base,
                                           const std::vector<Eigen::Vector3d>& targets_Base, std::string& far);

void writeClosedLoopFigure(const experiments::ClosedLoopRun& run, const std::vector<Eigen::Vector3d>& targets_Base,
                           const std::string& title, const std::string& path);

/// Sec. V-A: the distribution of the samples' tip errors before and after calibration.
void writeCalibrationFigure(const experiments::ModelAccuracy& m, const std::string& path);

/// Spin: true beta, Eq. 50 and the model-aided estimate; the bend angle.
void writeSpinFigure(const experiments::SpinRun& run, const std::string& path);

}  // namespace vine::tools
