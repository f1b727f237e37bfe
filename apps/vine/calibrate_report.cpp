#include "calibrate_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vine/plot/figure.hpp"
#include "vine/workspace.hpp"

namespace vine::cli {
namespace {

const cv::Scalar kBlack(0, 0, 0), kGreyBgr(190, 190, 190), kLineGrey(150, 150, 150);
const cv::Scalar kRed(40, 40, 220), kBlue(200, 110, 30), kOrange(30, 150, 250), kGreen(60, 160, 60);

std::string fixed3(double value) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3g", value);
  return buf;
}

double medianOf(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

// The top of the error scale [m]: the largest error, but at most 4 median errors, so that a
// few outliers do not hide the spread of the rest (larger errors saturate and are counted).
double errorScaleTop_m(const CalibrationResult& r) {
  const double largest = *std::max_element(r.errors_m.begin(), r.errors_m.end());
  return std::max(std::min(largest, 4.0 * medianOf(r.errors_m)), 1e-12);
}

// The steering surface at one alpha: where the measured tips should lie (Fig. 13's grey).
std::vector<Eigen::Vector3d> steeringSurface(const RobotParameters& robot, double alpha) {
  const KinematicsModel model(robot);
  WorkspaceSweepOptions sweep;
  sweep.samples = 20000;
  sweep.fixed_alpha = true;
  sweep.alpha = std::clamp(alpha, robot.limits.alpha_min, robot.limits.alpha_max);
  std::vector<Eigen::Vector3d> points;
  sweepWorkspace(model, sweep, [&](const std::vector<WorkspaceSample>& chunk) {
    for (const WorkspaceSample& s : chunk) points.push_back(s.p_BaseTip_Base);
  });
  return points;
}

struct TipViewData {
  std::vector<Eigen::Vector3d> measured_Base, predicted_Base, surface_Base;
  std::vector<double> error_fraction;  // error / largest error, for the colour
  std::vector<bool> held_out;
};

TipViewData tipViewData(const CalibrationResult& r, const std::vector<TipSample>& samples) {
  TipViewData d;
  const double top = errorScaleTop_m(r);
  std::vector<double> alphas;
  d.held_out.assign(samples.size(), false);
  for (std::size_t j : r.holdout_indices) d.held_out[j] = true;
  for (std::size_t j = 0; j < samples.size(); ++j) {
    d.measured_Base.push_back(r.base_in_tracker.baseFromTracker(samples[j].x_tracker_m));
    d.predicted_Base.push_back(r.base_in_tracker.baseFromTracker(r.predicted_x_tracker_m[j]));
    d.error_fraction.push_back(std::min(1.0, r.errors_m[j] / top));
    alphas.push_back(samples[j].alpha);
  }
  d.surface_Base = steeringSurface(r.robot, medianOf(alphas));
  return d;
}

// One orthographic view (axes a, b of the base frame) of the data of Fig. 13.
void drawTipView(plot::Figure& figure, int row, int col, int a, int b, const TipViewData& d) {
  static const char* kAxis[3] = {"x", "y", "z"};
  plot::Range ra, rb;
  for (const auto* set : {&d.measured_Base, &d.predicted_Base, &d.surface_Base}) {
    for (const Eigen::Vector3d& p : *set) {
      ra.include(p[a]);
      rb.include(p[b]);
    }
  }
  const std::string title = std::string("base frame, ") + kAxis[a] + "-" + kAxis[b] + " view";
  plot::Panel panel = figure.panel(row, col, title, std::string(kAxis[a]) + " [m]",
                                   std::string(kAxis[b]) + " [m]", ra, rb, true);
  for (const Eigen::Vector3d& p : d.surface_Base) panel.scatter(p[a], p[b], kGreyBgr);
  for (std::size_t j = 0; j < d.measured_Base.size(); ++j) {
    const Eigen::Vector3d &m = d.measured_Base[j], &q = d.predicted_Base[j];
    panel.line({q[a], m[a]}, {q[b], m[b]}, kLineGrey, 1);
  }
  for (std::size_t j = 0; j < d.measured_Base.size(); ++j) {
    const Eigen::Vector3d& m = d.measured_Base[j];
    panel.scatter(m[a], m[b], d.held_out[j] ? kRed : kBlack, 6);
    panel.scatter(m[a], m[b], plot::colormap(d.error_fraction[j]), 4);
    panel.scatter(d.predicted_Base[j][a], d.predicted_Base[j][b], kBlack, 2);
  }
}

void drawColourScale(plot::Figure& figure, const CalibrationResult& r) {
  const double top_mm = 1e3 * errorScaleTop_m(r);
  const auto saturated = std::count_if(r.errors_m.begin(), r.errors_m.end(),
                                       [&](double e) { return 1e3 * e > top_mm; });
  plot::Panel panel = figure.panel(1, 1, "colour: |predicted - measured| (summary below)",
                                   "error [mm]", "", plot::Range{0.0, top_mm},
                                   plot::Range{0.0, 1.0});
  const int steps = 64;
  for (int k = 0; k < steps; ++k) {
    panel.bar(top_mm * k / steps, top_mm * (k + 1) / steps, 0.25, plot::colormap((k + 0.5) / steps));
  }
  std::vector<std::string> lines = {
      std::to_string(r.fit_indices.size()) + " fitted samples, " +
          std::to_string(r.free_parameters) + " free parameters",
      "mean " + fixed3(1e3 * r.mean_error_m) + " mm, median " + fixed3(1e3 * r.median_error_m) +
          " mm, max " + fixed3(1e3 * r.max_error_m) + " mm",
      "circles: measured; black dots: model; grey: steering surface",
      std::to_string(saturated) + " samples above the scale (" + fixed3(top_mm) + " mm) in yellow"};
  if (r.holdout_mean_error_m) {
    lines.push_back(std::to_string(r.holdout_indices.size()) + " held out (red rings): mean " +
                    fixed3(1e3 * *r.holdout_mean_error_m) + " mm");
  }
  for (std::size_t k = 0; k < lines.size(); ++k) {
    panel.text(0.02 * top_mm, 0.9 - 0.1 * k, lines[k], kBlack);
  }
}

}  // namespace

void writeTipFigure(const CalibrationResult& r, const std::vector<TipSample>& samples,
                    const std::string& path) {
  const TipViewData d = tipViewData(r, samples);
  plot::Figure figure(2, 2, 640, 560);
  drawTipView(figure, 0, 0, 0, 1, d);
  drawTipView(figure, 0, 1, 0, 2, d);
  drawTipView(figure, 1, 0, 1, 2, d);
  drawColourScale(figure, r);
  figure.save(path);
}

void writeErrorHistogram(const CalibrationResult& r, const std::string& path) {
  const double top_mm = 1e3 * errorScaleTop_m(r);
  const double n = static_cast<double>(r.errors_m.size());
  const int bins = std::clamp(static_cast<int>(std::ceil(2.0 * std::sqrt(n))), 8, 40);
  const double width = top_mm / bins;
  // Bin `bins` is the overflow (errors above the scale), drawn one bin width to the right.
  std::vector<int> fit_counts(bins + 1, 0), holdout_counts(bins + 1, 0);
  auto binOf = [&](double error_m) {
    const double x = 1e3 * error_m / width;
    return x > bins ? bins : std::min(bins - 1, static_cast<int>(x));
  };
  for (std::size_t j : r.fit_indices) ++fit_counts[binOf(r.errors_m[j])];
  for (std::size_t j : r.holdout_indices) ++holdout_counts[binOf(r.errors_m[j])];
  int tallest = 1;
  for (int b = 0; b <= bins; ++b) tallest = std::max(tallest, fit_counts[b] + holdout_counts[b]);
  plot::Figure figure(1, 1, 800, 560);
  plot::Panel panel = figure.panel(0, 0, "tip errors (blue: fitted, orange: held out)",
                                   "|predicted - measured| [mm]", "samples",
                                   plot::Range{0.0, top_mm + 1.5 * width},
                                   plot::Range{0.0, 1.2 * tallest});
  for (int b = 0; b <= bins; ++b) {
    const double x0 = b < bins ? b * width : top_mm + 0.5 * width;
    panel.bar(x0, x0 + width, fit_counts[b] + holdout_counts[b], kOrange);
    panel.bar(x0, x0 + width, fit_counts[b], kBlue);
  }
  const int overflow = fit_counts[bins] + holdout_counts[bins];
  if (overflow > 0) {
    panel.text(top_mm - 2.0 * width, overflow + 0.06 * tallest,
               std::to_string(overflow) + " > " + fixed3(top_mm) + " mm", kBlack);
  }
  const double mean_mm = 1e3 * r.mean_error_m, median_mm = 1e3 * r.median_error_m;
  panel.line({mean_mm, mean_mm}, {0.0, 1.1 * tallest}, kRed, 2);
  panel.line({median_mm, median_mm}, {0.0, 1.1 * tallest}, kGreen, 2);
  panel.text(mean_mm, 1.12 * tallest, " mean " + fixed3(mean_mm) + " mm", kRed);
  panel.text(median_mm, 1.04 * tallest, " median " + fixed3(median_mm) + " mm", kGreen);
  figure.save(path);
}

void writeCurvatureFigure(const std::vector<CurvatureSample>& samples, const CurvatureFit& fit,
                          const std::optional<KinematicsModel::CurvatureCoefficients>& model,
                          const std::string& path) {
  plot::Range pressure{0.0, 0.0}, curvature{0.0, 0.0};
  for (const CurvatureSample& s : samples) {
    pressure.include(1.1 * s.pressure_kpa);
    curvature.include(1.2 * s.curvature_per_m);
  }
  std::vector<double> ps, fitted, predicted;
  for (int k = 0; k <= 200; ++k) {
    ps.push_back(pressure.max * k / 200.0);
    fitted.push_back(fit.coefficients.curvatureAt(ps.back()));
    if (model) predicted.push_back(model->curvatureAt(ps.back()));
    curvature.include(1.1 * fitted.back());
  }
  plot::Figure figure(1, 1, 800, 560);
  plot::Panel panel = figure.panel(0, 0, "Eq. 52: curvature against sPAM pressure (Fig. 14)",
                                   "pressure [kPa]", "curvature [1/m]", pressure, curvature);
  if (model) panel.line(ps, predicted, kLineGrey, 2);
  panel.line(ps, fitted, kBlack, 2);
  for (const CurvatureSample& s : samples) panel.scatter(s.pressure_kpa, s.curvature_per_m, kBlue, 6);
  const double x0 = 0.45 * pressure.max;
  panel.text(x0, 0.25 * curvature.max, "blue: measured", kBlue);
  panel.text(x0, 0.18 * curvature.max,
             "black: fit k1 = " + fixed3(fit.coefficients.k1_per_m_kpa) + " 1/(m kPa), k2 = " +
                 fixed3(fit.coefficients.k2_per_kpa) + " 1/kPa", kBlack);
  if (model) panel.text(x0, 0.11 * curvature.max, "grey: the robot file's model", kLineGrey);
  figure.save(path);
}

void writeGrowthFigure(const std::vector<GrowthTrialPlot>& trials, const std::string& path) {
  plot::Range length{0.0, 0.0}, deflection{0.0, 0.0};
  for (const GrowthTrialPlot& t : trials) {
    for (const GrowthTrialPoint& p : t.points) {
      length.include(1.05 * p.length_m);
      deflection.include(1.1 * p.p_m.y());
    }
  }
  plot::Figure figure(1, 1, 800, 560);
  plot::Panel panel = figure.panel(0, 0, "growth at constant pressure: tip deflection (Fig. 15)",
                                   "backbone length [m]", "deflection from the straight line [m]",
                                   length, deflection);
  for (std::size_t k = 0; k < trials.size(); ++k) {
    const GrowthTrialPlot& t = trials[k];
    const cv::Scalar colour =
        plot::colormap(trials.size() > 1 ? 0.85 * k / (trials.size() - 1.0) : 0.0);
    std::vector<double> s, y;
    const double longest = t.points.empty() ? 0.0 : t.points.back().length_m;
    for (int i = 0; i <= 100; ++i) {
      s.push_back(longest * i / 100.0);
      y.push_back(constantCurvatureTip(t.fit.curvature_per_m, s.back()).y());
    }
    panel.line(s, y, colour, 2);
    for (const GrowthTrialPoint& p : t.points) panel.scatter(p.length_m, p.p_m.y(), colour, 5);
    panel.text(0.03 * length.max, deflection.max * (0.92 - 0.07 * k),
               fixed3(t.pressure_kpa) + " kPa: curvature " + fixed3(t.fit.curvature_per_m) + " 1/m",
               colour);
  }
  figure.save(path);
}

}  // namespace vine::cli
