#pragma once
// Figures of `vine calibrate` (PNG via vine::plot): measured against predicted tips (Fig. 13),
// the error histogram, curvature against pressure (Fig. 14) and growth trials (Fig. 15).
#include <optional>
#include <string>
#include <vector>

#include "vine/calibration.hpp"
#include "vine/curvature_fit.hpp"

namespace vine::cli {

/// Fig. 13: measured tips (circles coloured by error, holdout samples ringed in red), the
/// model's predictions (black dots joined to them) and the steering surface at the data's
/// median alpha (grey), in three orthographic views of the base frame, plus the colour scale.
void writeTipFigure(const CalibrationResult& result, const std::vector<TipSample>& samples,
                    const std::string& path);

/// Histogram of tip errors [mm]: fitted samples (blue), holdout samples stacked (orange),
/// with the mean and median marked.
void writeErrorHistogram(const CalibrationResult& result, const std::string& path);

/// Fig. 14: measured curvature against pressure, the fitted Eq. 52 curve, and optionally the
/// curve a robot file predicts (KinematicsModel::curvatureCoefficients).
void writeCurvatureFigure(const std::vector<CurvatureSample>& samples, const CurvatureFit& fit,
                          const std::optional<KinematicsModel::CurvatureCoefficients>& model,
                          const std::string& path);

struct GrowthTrialPlot {
  double pressure_kpa = 0.0;
  std::vector<GrowthTrialPoint> points;
  GrowthTrialFit fit;
};

/// Fig. 15: tip deflection from the straight line against length, measured (circles) and the
/// fitted constant-curvature arc (lines), one colour per trial.
void writeGrowthFigure(const std::vector<GrowthTrialPlot>& trials, const std::string& path);

}  // namespace vine::cli
