#include "vine/tools/calibrate_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vine/plot/figure.hpp"
#include "vine/sample_statistics.hpp"
#include "vine/workspace.hpp"

namespace vine::tools {
namespace {

// Palette indices (plot/include/vine/plot/figure.hpp: Okabe-Ito).
constexpr int kBlue = 0, kVermillion = 1, kGreen = 2, kBlack = 7;

std::string shortNumber(double value) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3g", value);
  return buf;
}

// The top of the error scale [m]: the largest error, but at most 4 median errors, so that a
// few outliers do not hide the spread of the rest (larger errors saturate and are counted).
double errorScaleTop_m(const CalibrationResult& r) {
  const double largest = *std::max_element(r.errors_m.begin(), r.errors_m.end());
  return std::max(std::min(largest, 4.0 * medianOf(r.errors_m)), 1e-12);
}

// The steering surface at one alpha: where the measured tips should lie (Fig. 13's grey;
// 5000 points draw it and keep the PDF small).
std::vector<Eigen::Vector3d> steeringSurface(const RobotParameters& robot, double alpha) {
  const KinematicsModel model(robot);
  WorkspaceSweepOptions sweep;
  sweep.samples = 5000;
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
  std::vector<double> error_mm;
  std::vector<bool> held_out;
  double median_alpha = 0.0;
};

TipViewData tipViewData(const CalibrationResult& r, const std::vector<TipSample>& samples) {
  TipViewData d;
  std::vector<double> alphas;
  d.held_out.assign(samples.size(), false);
  for (std::size_t j : r.holdout_indices) d.held_out[j] = true;
  for (std::size_t j = 0; j < samples.size(); ++j) {
    d.measured_Base.push_back(r.base_in_tracker.baseFromTracker(samples[j].x_tracker_m));
    d.predicted_Base.push_back(r.base_in_tracker.baseFromTracker(r.predicted_x_tracker_m[j]));
    d.error_mm.push_back(1e3 * r.errors_m[j]);
    alphas.push_back(samples[j].alpha);
  }
  d.median_alpha = medianOf(alphas);
  d.surface_Base = steeringSurface(r.robot, d.median_alpha);
  return d;
}

// One orthographic view (axes a, b of the base frame) of the data of Fig. 13.
void drawTipView(plot::Figure& figure, int col, int a, int b, const TipViewData& d, double top_mm) {
  static const char* kAxis[3] = {"x", "y", "z"};
  std::vector<double> surface_a, surface_b, joins_a, joins_b, predicted_a, predicted_b, measured_a, measured_b,
      held_a, held_b;
  for (const Eigen::Vector3d& p : d.surface_Base) {
    surface_a.push_back(p[a]);
    surface_b.push_back(p[b]);
  }
  for (std::size_t j = 0; j < d.measured_Base.size(); ++j) {
    const Eigen::Vector3d &m = d.measured_Base[j], &q = d.predicted_Base[j];
    joins_a.insert(joins_a.end(), {q[a], m[a], NAN});  // one segment per sample (NaN: a gap)
    joins_b.insert(joins_b.end(), {q[b], m[b], NAN});
    predicted_a.push_back(q[a]);
    predicted_b.push_back(q[b]);
    measured_a.push_back(m[a]);
    measured_b.push_back(m[b]);
    if (d.held_out[j]) {
      held_a.push_back(m[a]);
      held_b.push_back(m[b]);
    }
  }
  plot::Panel& panel = figure.panel(0, col, std::string(kAxis[a]) + "-" + kAxis[b] + " view of the base frame",
                                    std::string("base ") + kAxis[a] + " [m]", std::string("base ") + kAxis[b] + " [m]",
                                    {}, {}, true);
  panel.points(surface_a, surface_b, "steering surface at alpha " + shortNumber(d.median_alpha), plot::kGrey, 1.0);
  panel.line(joins_a, joins_b, {"model to measured", plot::kGrey, false, 0.8});
  if (!held_a.empty()) panel.points(held_a, held_b, "held out of the fit", kVermillion, 9.0, "s");
  panel.colouredPoints(measured_a, measured_b, d.error_mm, "measured tip: |predicted - measured| [mm]", 0.0, top_mm, 5.0);
  panel.points(predicted_a, predicted_b, "model's tip", kBlack, 2.0);
}

}  // namespace

void writeTipFigure(const CalibrationResult& r, const std::vector<TipSample>& samples, const std::string& path) {
  const TipViewData d = tipViewData(r, samples);
  const double top_mm = 1e3 * errorScaleTop_m(r);
  const auto saturated = std::count_if(r.errors_m.begin(), r.errors_m.end(), [&](double e) { return 1e3 * e > top_mm; });
  std::string title = "Fig. 13: measured and predicted tips: " + std::to_string(r.fit_indices.size()) +
                      " fitted samples, " + std::to_string(r.free_parameters) + " free parameters; error mean " +
                      shortNumber(1e3 * r.mean_error_m) + " mm, median " + shortNumber(1e3 * r.median_error_m) +
                      " mm, max " + shortNumber(1e3 * r.max_error_m) + " mm (" + std::to_string(saturated) +
                      " above the colour scale)";
  if (r.holdout_mean_error_m) {
    title += "; " + std::to_string(r.holdout_indices.size()) + " held out: mean " +
             shortNumber(1e3 * *r.holdout_mean_error_m) + " mm";
  }
  plot::Figure figure(1, 3, 560, 520);
  figure.title(title);
  drawTipView(figure, 0, 0, 1, d, top_mm);
  drawTipView(figure, 1, 0, 2, d, top_mm);
  drawTipView(figure, 2, 1, 2, d, top_mm);
  figure.save(path);
}

void writeErrorHistogram(const CalibrationResult& r, const std::string& path) {
  const double top_mm = 1e3 * errorScaleTop_m(r);
  const double n = static_cast<double>(r.errors_m.size());
  const int bins = std::clamp(static_cast<int>(std::ceil(2.0 * std::sqrt(n))), 8, 40);
  const double width = top_mm / bins;
  // Bin `bins` is the overflow (errors above the scale), drawn one bin width to the right.
  std::vector<double> left, fit_counts(bins + 1, 0.0), all_counts(bins + 1, 0.0);
  auto binOf = [&](double error_m) {
    const double x = 1e3 * error_m / width;
    return x > bins ? bins : std::min(bins - 1, static_cast<int>(x));
  };
  for (std::size_t j : r.fit_indices) ++fit_counts[binOf(r.errors_m[j])];
  for (int b = 0; b <= bins; ++b) all_counts[b] = fit_counts[b];
  for (std::size_t j : r.holdout_indices) ++all_counts[binOf(r.errors_m[j])];
  for (int b = 0; b <= bins; ++b) left.push_back(b < bins ? b * width : top_mm + 0.5 * width);
  plot::Figure figure(1, 1, 800, 520);
  plot::Panel& panel = figure.panel(0, 0, "tip errors after the fit", "|predicted - measured| [mm]", "samples");
  if (!r.holdout_indices.empty()) panel.bars(left, all_counts, width, "held out of the fit", kVermillion);
  panel.bars(left, fit_counts, width, "fitted", kBlue);
  if (all_counts[bins] > 0) {
    panel.note(top_mm + 0.5 * width, all_counts[bins],
               shortNumber(all_counts[bins]) + " > " + shortNumber(top_mm) + " mm");
  }
  panel.vline(1e3 * r.mean_error_m, "fitted samples' mean " + shortNumber(1e3 * r.mean_error_m) + " mm", kBlack);
  panel.vline(1e3 * r.median_error_m, "fitted samples' median " + shortNumber(1e3 * r.median_error_m) + " mm", kGreen);
  figure.save(path);
}

}  // namespace vine::tools
