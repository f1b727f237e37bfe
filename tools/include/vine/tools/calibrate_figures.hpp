#pragma once
// The report figures of `vine calibrate --report DIR` (each FIGURE.json drawn into FIGURE.png
// and FIGURE.pdf by vine_tools.figures, plot/include/vine/plot/figure.hpp). Fig. 14 and 15 of
// `vine calibrate curvature | growth` are the report's (report_figures.hpp).
#include <string>
#include <vector>

#include "vine/calibration.hpp"

namespace vine::tools {

/// Fig. 13: measured tips coloured by their error [mm] (a colour bar; errors above the
/// scale, at most 4 median errors, saturate), samples held out of the fit marked, the
/// model's predictions joined to them and the steering surface at the data's median alpha,
/// in three orthographic views of the base frame; the fit's numbers in the title.
void writeTipFigure(const CalibrationResult& result, const std::vector<TipSample>& samples,
                    const std::string& path);

/// Histogram of tip errors [mm]: fitted samples, held-out samples stacked on them, errors
/// above the scale in one overflow bin, the mean and median marked.
void writeErrorHistogram(const CalibrationResult& result, const std::string& path);

}  // namespace vine::tools
