#include "vine/tools/evaluate_plots.hpp"

#include <algorithm>
#include <cmath>

#include "vine/plot/figure.hpp"

namespace vine::tools {
namespace {

constexpr int kBins = 6;
constexpr int kBarColour = 0, kFailColour = 1;  // palette: blue, vermillion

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

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// A factor's axis label with its unit, from the unit suffix of its name (scenarioFactors():
/// spam1_angle_offset_deg -> "spam1 angle offset [deg]").
std::string factorAxisLabel(const std::string& name) {
  static const std::vector<std::pair<std::string, std::string>> kUnits = {
      {"_deg_per_sqrt_s", "[deg/sqrt(s)]"}, {"_deg_per_s", "[deg/s]"}, {"_per_s", "[1/s]"}, {"_deg", "[deg]"},
      {"_m", "[m]"}, {"_s", "[s]"}, {"_ratio", "ratio, true robot / model [-]"}};
  auto words = [](std::string s) {
    std::replace(s.begin(), s.end(), '_', ' ');
    return s;
  };
  for (const auto& [suffix, unit] : kUnits) {
    if (endsWith(name, suffix)) return words(name.substr(0, name.size() - suffix.size())) + " " + unit;
  }
  if (name == "targets" || name == "lights" || name == "hidden_targets") return "number of " + words(name);
  if (name == "start_alpha") return "start alpha (length / equilibrium length) [-]";
  return words(name) + " [0 off, 1 on]";  // the simulated effects (gravity, tip_mass ...)
}

void histogramPanel(plot::Figure& figure, int col, const std::string& title, const std::string& x_label,
                    const std::string& what, const std::vector<double>& values, double marker_x,
                    const std::string& marker_label) {
  const Histogram h = histogram(values, 12);
  plot::Range x, y;
  x.include(h.lo);
  x.include(h.lo + h.width * static_cast<double>(h.counts.size()));
  if (std::isfinite(marker_x)) x.include(marker_x);
  y.include(0.0);
  for (int c : h.counts) y.include(c * 1.1 + 1.0);
  plot::Panel panel = figure.panel(0, col, title, x_label, "number of " + what, x, y);
  std::vector<double> left, height;
  for (std::size_t b = 0; b < h.counts.size(); ++b) {
    left.push_back(h.lo + h.width * b + 0.05 * h.width);
    height.push_back(h.counts[b]);
  }
  panel.bars(left, height, 0.9 * h.width, "", kBarColour);
  if (std::isfinite(marker_x)) panel.vline(marker_x, marker_label, kFailColour);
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
  plot::Range x, y{0.0, 115.0};
  x.include(h.lo);
  x.include(h.lo + h.width * kBins);
  const std::string label = factorAxisLabel(name);
  std::string title = label.substr(0, label.find_first_of(",["));  // the label without its unit
  while (!title.empty() && title.back() == ' ') title.pop_back();
  plot::Panel panel = figure.panel(row, col, title, label, "successful runs [%]", x, y);
  std::vector<double> left, share;
  for (int b = 0; b < kBins; ++b) {
    if (h.counts[b] == 0) continue;
    const double x0 = h.lo + h.width * b;
    left.push_back(x0 + 0.05 * h.width);
    share.push_back(100.0 * successes[b] / h.counts[b]);
    panel.note(x0 + 0.2 * h.width, 106.0, std::to_string(h.counts[b]));
  }
  panel.bars(left, share, 0.9 * h.width, "", kBarColour);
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
  figure.title("Successful runs against each factor that varied (number above a bar: runs in its bin)");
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
  plot::Figure figure(1, 1, 1100, 260 + 22 * causes);
  plot::Range x{0.0, static_cast<double>(std::max(1, causes)) + 1.0}, y{0.0, 1.0};
  for (const auto& [cause, ids] : totals.failures_by_cause) y.include(ids.size() * 1.15 + 1.0);
  plot::Panel panel = figure.panel(0, 0, "failed runs by cause (" + std::to_string(totals.runs - totals.successes) + " of " +
                                             std::to_string(totals.runs) + ")", "cause (numbered as in the legend)",
                                   "number of runs", x, y);
  std::vector<std::pair<double, std::string>> ticks;
  int i = 0;
  for (const auto& [cause, ids] : totals.failures_by_cause) {
    ++i;  // each cause its bar and its legend entry, numbered as its tick
    panel.bars({i - 0.4}, {static_cast<double>(ids.size())}, 0.8,
               std::to_string(i) + ": " + cause + " (" + std::to_string(ids.size()) + ")", kFailColour);
    ticks.push_back({static_cast<double>(i), std::to_string(i)});
  }
  panel.xTicks(ticks);
  if (causes == 0) panel.note(0.4, 0.5, "no failures");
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
  figure.title("Targets of the sweep's runs");
  histogramPanel(figure, 0, "time to reach (" + std::to_string(times.size()) + " targets reached)",
                 "scenario time [s]", "targets", times, std::nan(""), "");
  histogramPanel(figure, 1, "closest approach (" + std::to_string(closest_cm.size()) + " targets)",
                 "tip to target [cm]", "targets", closest_cm, 5.0, "reach radius (5 cm)");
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
