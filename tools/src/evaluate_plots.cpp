#include "vine/tools/evaluate_plots.hpp"

#include <algorithm>
#include <cmath>

#include "vine/plot/figure.hpp"

namespace vine::tools {
namespace {

const cv::Scalar kBar(200, 120, 40), kFail(40, 60, 200), kText(0, 0, 0);
constexpr int kBins = 6;

struct Histogram {
  double lo = 0.0, width = 1.0;
  std::vector<int> counts;
};

Histogram histogram(const std::vector<double>& values, int bins) {
  Histogram h;
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  if (values.empty()) return h;
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  h.lo = *lo;
  h.width = *hi > *lo ? (*hi - *lo) / bins : 1.0;
  for (double v : values) h.counts[std::min(bins - 1, static_cast<int>((v - h.lo) / h.width))]++;
  return h;
}

void histogramPanel(plot::Figure& figure, int col, const std::string& title, const std::string& x_label,
                    const std::vector<double>& values, double marker_x) {
  const Histogram h = histogram(values, 12);
  plot::Range x, y;
  x.include(h.lo);
  x.include(h.lo + h.width * static_cast<double>(h.counts.size()));
  if (std::isfinite(marker_x)) x.include(marker_x);
  y.include(0.0);
  for (int c : h.counts) y.include(c * 1.1 + 1.0);
  plot::Panel panel = figure.panel(0, col, title, x_label, "count", x, y);
  for (std::size_t b = 0; b < h.counts.size(); ++b) {
    panel.bar(h.lo + h.width * b + 0.05 * h.width, h.lo + h.width * (b + 0.95), h.counts[b], kBar);
  }
  if (std::isfinite(marker_x)) panel.line({marker_x, marker_x}, {0.0, y.max}, kFail, 1);
}

/// Success share per bin of one factor (bins of equal width over the values seen).
void factorPanel(plot::Figure& figure, int row, int col, const std::string& name,
                 const std::vector<experiments::RunResult>& results, std::size_t factor) {
  std::vector<double> values;
  for (const experiments::RunResult& r : results) values.push_back(r.factors[factor].second);
  const Histogram h = histogram(values, kBins);
  std::vector<int> successes(h.counts.size(), 0);
  for (const experiments::RunResult& r : results) {
    const int b = std::min(kBins - 1, static_cast<int>((r.factors[factor].second - h.lo) / h.width));
    successes[b] += r.success();
  }
  plot::Range x, y{0.0, 1.15};
  x.include(h.lo);
  x.include(h.lo + h.width * kBins);
  plot::Panel panel = figure.panel(row, col, name, name, "success", x, y);
  for (int b = 0; b < kBins; ++b) {
    if (h.counts[b] == 0) continue;
    const double x0 = h.lo + h.width * b;
    panel.bar(x0 + 0.05 * h.width, x0 + 0.95 * h.width, static_cast<double>(successes[b]) / h.counts[b], kBar);
    panel.text(x0 + 0.2 * h.width, 1.07, std::to_string(h.counts[b]), kText);
  }
}

std::string successVsFactors(const std::vector<experiments::RunResult>& results, const std::string& dir) {
  std::vector<std::size_t> varying;  // factors with more than one value in the sweep
  for (std::size_t f = 0; f < results.front().factors.size(); ++f) {
    const double first = results.front().factors[f].second;
    if (std::any_of(results.begin(), results.end(), [&](const auto& r) { return r.factors[f].second != first; })) {
      varying.push_back(f);
    }
  }
  if (varying.empty()) varying.push_back(0);
  const int cols = 4, rows = static_cast<int>((varying.size() + cols - 1) / cols);
  plot::Figure figure(rows, cols, 420, 300);
  for (std::size_t i = 0; i < varying.size(); ++i) {
    factorPanel(figure, static_cast<int>(i) / cols, static_cast<int>(i) % cols, results.front().factors[varying[i]].first,
                results, varying[i]);
  }
  const std::string path = dir + "/success_vs_factors.png";
  figure.save(path);
  return path;
}

std::string failuresByCause(const experiments::SweepTotals& totals, const std::string& dir) {
  const int causes = static_cast<int>(totals.failures_by_cause.size());
  plot::Figure figure(1, 1, 1100, 160 + 22 * causes);
  plot::Range x{0.0, static_cast<double>(std::max(1, causes))}, y{0.0, 1.0};
  for (const auto& [cause, ids] : totals.failures_by_cause) y.include(ids.size() * 1.15 + 1.0);
  plot::Panel panel = figure.panel(0, 0, "failed runs by cause (" + std::to_string(totals.runs - totals.successes) + " of " +
                                             std::to_string(totals.runs) + ")", "cause", "runs", x, y);
  int i = 0;
  for (const auto& [cause, ids] : totals.failures_by_cause) {
    panel.bar(i + 0.1, i + 0.9, static_cast<double>(ids.size()), kFail);
    panel.text(i + 0.4, static_cast<double>(ids.size()) + 0.3, std::to_string(i + 1), kText);
    panel.text(x.min + 0.02 * x.max, y.max * (0.95 - 0.8 * i / std::max(1, causes)),
               std::to_string(i + 1) + ": " + cause + " (" + std::to_string(ids.size()) + ")", kText);
    ++i;
  }
  if (causes == 0) panel.text(0.4, 0.5, "no failures", kText);
  const std::string path = dir + "/failures_by_cause.png";
  figure.save(path);
  return path;
}

std::string reachHistograms(const std::vector<experiments::RunResult>& results, const std::string& dir) {
  std::vector<double> times, closest_cm;
  for (const experiments::RunResult& r : results) {
    for (const experiments::TargetResult& t : r.targets) {
      if (t.reached && t.time_s >= 0.0) times.push_back(t.time_s);
      if (t.closest_approach_m >= 0.0) closest_cm.push_back(100.0 * t.closest_approach_m);
    }
  }
  plot::Figure figure(1, 2, 640, 420);
  histogramPanel(figure, 0, "time to reach (" + std::to_string(times.size()) + " targets reached)",
                 "scenario time [s]", times, std::nan(""));
  histogramPanel(figure, 1, "closest approach (" + std::to_string(closest_cm.size()) + " targets; red: 5 cm reach)",
                 "tip to target [cm]", closest_cm, 5.0);
  const std::string path = dir + "/reach_histograms.png";
  figure.save(path);
  return path;
}

}  // namespace

std::vector<std::string> writeEvaluatePlots(const std::vector<experiments::RunResult>& results, const std::string& dir) {
  if (results.empty()) return {};
  plot::DrawingBatch batch;  // the three figures in one Python process
  std::vector<std::string> written{successVsFactors(results, dir), failuresByCause(experiments::sweepTotals(results), dir),
                                   reachHistograms(results, dir)};
  batch.draw();
  return written;
}

}  // namespace vine::tools
