#include "vine/plot/figure.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/plot/python_tools.hpp"

namespace vine::plot {
namespace {

thread_local DrawingBatch* current_batch = nullptr;

// FIGURE.json files -> their PNG and PDF, all in one run of python/vine_tools/figures.py.
void drawFigures(const std::vector<std::string>& json_paths) {
  if (json_paths.empty()) return;
  const int status = runPythonModule("vine_tools.figures", json_paths);
  if (status == 0) return;
  std::string names;
  for (const std::string& path : json_paths) names += (names.empty() ? "" : ", ") + path.substr(0, path.size() - 5) + ".png";
  throw InvalidInput(names + ": drawing failed (vine_tools.figures exit " + std::to_string(status) + ")");
}

// Okabe-Ito (colour-blind safe), then the reference grey (kGrey).
const char* const kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00",
                                "#56B4E9", "#F0E442", "#000000", "#999999"};
constexpr int kCycled = 7;  // next-colour cycling skips black and grey

std::string hexOf(const cv::Scalar& bgr) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02X%02X%02X", static_cast<int>(bgr[2]) & 255, static_cast<int>(bgr[1]) & 255,
                static_cast<int>(bgr[0]) & 255);
  return buf;
}

nlohmann::json finiteOrNull(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
  return a;
}

nlohmann::json rangeJson(const Range& r) {
  return r.valid() ? nlohmann::json::array({r.min, r.max}) : nlohmann::json(nullptr);
}

}  // namespace

void Range::include(double v) {
  if (!std::isfinite(v)) return;
  min = std::min(min, v);
  max = std::max(max, v);
}

Panel::Panel(std::string title, std::string x_label, std::string y_label, Range x, Range y, bool equal_aspect)
    : state_(std::make_shared<State>()) {
  state_->title = std::move(title);
  state_->x_label = std::move(x_label);
  state_->y_label = std::move(y_label);
  state_->x = x;
  state_->y = y;
  state_->equal_aspect = equal_aspect;
}

std::string Panel::nextColour(int colour) {
  if (colour >= 0) return kPalette[std::min(colour, kGrey)];
  return kPalette[state_->next_colour++ % kCycled];
}

Panel& Panel::line(const std::vector<double>& xs, const std::vector<double>& ys, const LineStyle& style) {
  VINE_DEMAND(xs.size() == ys.size());
  Series s;
  s.kind = "line";
  s.x = xs, s.y = ys, s.label = style.label, s.colour = nextColour(style.colour);
  s.dashed = style.dashed, s.width = style.width;
  state_->series.push_back(std::move(s));
  return *this;
}

Panel& Panel::points(const std::vector<double>& xs, const std::vector<double>& ys, const std::string& label,
                     int colour, double size_pt, const std::string& marker) {
  VINE_DEMAND(xs.size() == ys.size());
  Series s;
  s.kind = "points";
  s.x = xs, s.y = ys, s.label = label, s.colour = nextColour(colour), s.size = size_pt, s.marker = marker;
  state_->series.push_back(std::move(s));
  return *this;
}

Panel& Panel::colouredPoints(const std::vector<double>& xs, const std::vector<double>& ys,
                             const std::vector<double>& values, const std::string& colourbar_label, double vmin,
                             double vmax, double size_pt, const std::string& colourbar_group) {
  VINE_DEMAND(xs.size() == ys.size() && xs.size() == values.size());
  Series s;
  s.kind = "coloured_points";
  s.x = xs, s.y = ys, s.values = values, s.label = colourbar_label, s.vmin = vmin, s.vmax = vmax, s.size = size_pt;
  s.colourbar_group = colourbar_group;
  state_->series.push_back(std::move(s));
  return *this;
}

Panel& Panel::bars(const std::vector<double>& x_left, const std::vector<double>& heights, double width,
                   const std::string& label, int colour) {
  VINE_DEMAND(x_left.size() == heights.size());
  Series s;
  s.kind = "bars";
  s.x = x_left, s.y = heights, s.width = width, s.label = label, s.colour = nextColour(colour);
  state_->series.push_back(std::move(s));
  return *this;
}

Panel& Panel::span(double x0, double x1, const std::string& label) {
  Series s;
  s.kind = "span";
  s.x = {x0, x1}, s.label = label, s.colour = kPalette[kGrey];
  state_->series.push_back(std::move(s));
  return *this;
}

Panel& Panel::vline(double x, const std::string& label, int colour) {
  Series s;
  s.kind = "vline";
  s.x = {x}, s.label = label, s.colour = nextColour(colour);
  state_->series.push_back(std::move(s));
  return *this;
}

Panel& Panel::hline(double y, const std::string& label, int colour) {
  Series s;
  s.kind = "hline";
  s.y = {y}, s.label = label, s.colour = nextColour(colour);
  state_->series.push_back(std::move(s));
  return *this;
}

Panel& Panel::note(double x, double y, const std::string& text) {
  Series s;
  s.kind = "text";
  s.x = {x}, s.y = {y}, s.text = text, s.colour = kPalette[7];
  state_->series.push_back(std::move(s));
  return *this;
}

Panel& Panel::image(const std::string& file_name, int width_px, int height_px) {
  VINE_DEMAND(file_name.find('/') == std::string::npos && width_px > 0 && height_px > 0);
  Series s;
  s.kind = "image";
  s.x = {-0.5, width_px - 0.5}, s.y = {-0.5, height_px - 0.5}, s.file = file_name;  // the outer edges of the pixels
  state_->series.push_back(std::move(s));
  return *this;
}

Panel& Panel::imageAxes(int width_px, int height_px) {
  VINE_DEMAND(width_px > 0 && height_px > 0);
  state_->x = {-0.5, width_px - 0.5};
  state_->y = {-0.5, height_px - 0.5};
  state_->image_axes = true;
  return *this;
}

Panel& Panel::logX() {
  state_->log_x = true;
  return *this;
}

Panel& Panel::logY() {
  state_->log_y = true;
  return *this;
}

Panel& Panel::xTicks(const std::vector<std::pair<double, std::string>>& ticks) {
  state_->x_ticks = ticks;
  return *this;
}

Panel::Series& Panel::scatterGroup(double size_pt) {
  std::vector<Series>& all = state_->series;
  if (all.empty() || all.back().kind != "scatter" || all.back().size != size_pt) {
    Series s;
    s.kind = "scatter";
    s.size = size_pt;
    all.push_back(std::move(s));
  }
  return all.back();
}

void Panel::scatter(double x, double y, const cv::Scalar& bgr, int radius_px) {
  Series& s = scatterGroup(radius_px <= 1 ? 1.0 : 2.0 * radius_px);
  s.x.push_back(x);
  s.y.push_back(y);
  s.colours.push_back(hexOf(bgr));
}

void Panel::line(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& bgr,
                 int thickness_px) {
  LineStyle style;
  style.width = thickness_px;
  line(xs, ys, style);
  state_->series.back().colour = hexOf(bgr);
  --state_->next_colour;
}

void Panel::bar(double x0, double x1, double height, const cv::Scalar& bgr) {
  bars({x0}, {height}, x1 - x0, "", 0);
  state_->series.back().colour = hexOf(bgr);
}

void Panel::text(double x, double y, const std::string& s, const cv::Scalar& bgr) {
  note(x, y, s);
  state_->series.back().colour = hexOf(bgr);
}

std::string Panel::json(int row, int col) const {
  constexpr std::size_t kMaxPoints = 20000;  // per series: a readable figure and a small data file
  nlohmann::json series = nlohmann::json::array();
  for (const Series& s : state_->series) {
    const std::size_t stride = s.kind == "scatter" || s.kind == "coloured_points" ? 1 + s.x.size() / kMaxPoints : 1;
    auto thin = [&](const std::vector<double>& v) {
      std::vector<double> out;
      for (std::size_t k = 0; k < v.size(); k += stride) out.push_back(v[k]);
      return out;
    };
    nlohmann::json j = {{"kind", s.kind}, {"label", s.label}, {"colour", s.colour}};
    j["x"] = finiteOrNull(thin(s.x));
    j["y"] = finiteOrNull(thin(s.y));
    if (!s.values.empty()) j["values"] = finiteOrNull(thin(s.values));
    if (!s.colours.empty()) {
      std::vector<std::string> colours;
      for (std::size_t k = 0; k < s.colours.size(); k += stride) colours.push_back(s.colours[k]);
      j["colours"] = colours;
    }
    j["dashed"] = s.dashed, j["width"] = s.width, j["size"] = s.size;
    j["marker"] = s.marker.empty() ? "o" : s.marker;
    j["vmin"] = s.vmin, j["vmax"] = s.vmax, j["text"] = s.text;
    if (!s.file.empty()) j["file"] = s.file;
    if (!s.colourbar_group.empty()) j["colourbar_group"] = s.colourbar_group;
    series.push_back(j);
  }
  nlohmann::json ticks = nlohmann::json::array();
  for (const auto& [position, label] : state_->x_ticks) ticks.push_back({position, label});
  const nlohmann::json panel = {{"row", row}, {"col", col}, {"title", state_->title}, {"x_label", state_->x_label},
                                {"y_label", state_->y_label}, {"x_range", rangeJson(state_->x)},
                                {"y_range", rangeJson(state_->y)}, {"equal_aspect", state_->equal_aspect},
                                {"log_x", state_->log_x}, {"log_y", state_->log_y}, {"image_axes", state_->image_axes},
                                {"x_ticks", ticks},
                                {"series", series}};
  return panel.dump();
}

Figure::Figure(int rows, int cols, int panel_width_px, int panel_height_px)
    : rows_(rows), cols_(cols), panel_width_px_(panel_width_px), panel_height_px_(panel_height_px) {}

Panel& Figure::panel(int row, int col, const std::string& title, const std::string& x_label,
                     const std::string& y_label, Range x, Range y, bool equal_aspect) {
  VINE_DEMAND(row >= 0 && row < rows_ && col >= 0 && col < cols_);
  panels_.push_back({row, col, Panel(title, x_label, y_label, x, y, equal_aspect)});
  return panels_.back().panel;
}

Figure& Figure::title(const std::string& suptitle) {
  title_ = suptitle;
  return *this;
}

void Figure::save(const std::string& png_path) const {
  const std::string suffix = ".png";
  if (png_path.size() < suffix.size() || png_path.compare(png_path.size() - suffix.size(), suffix.size(), suffix) != 0) {
    throw InvalidInput(png_path + ": a figure's file name must end in .png");
  }
  const std::string stem = png_path.substr(0, png_path.size() - suffix.size());
  std::string text = "{\"rows\":" + std::to_string(rows_) + ",\"cols\":" + std::to_string(cols_) +
                     ",\"panel_size_in\":[" + std::to_string(panel_width_px_ / 100.0) + "," +
                     std::to_string(panel_height_px_ / 100.0) + "],\"title\":" + nlohmann::json(title_).dump() +
                     ",\"panels\":[";
  for (std::size_t k = 0; k < panels_.size(); ++k) {
    text += (k ? "," : "") + panels_[k].panel.json(panels_[k].row, panels_[k].col);
  }
  text += "]}\n";
  io::writeTextFileAtomically(stem + ".json", text);
  if (DrawingBatch* batch = DrawingBatch::current()) {
    batch->queued_json_.push_back(stem + ".json");
    return;
  }
  drawFigures({stem + ".json"});
}

DrawingBatch::DrawingBatch() : enclosing_(current_batch), uncaught_at_open_(std::uncaught_exceptions()) {
  current_batch = this;
}

DrawingBatch::~DrawingBatch() {
  current_batch = enclosing_;
  if (std::uncaught_exceptions() > uncaught_at_open_) return;
  try {
    draw();
  } catch (const std::exception& error) {
    std::cerr << error.what() << std::endl;
  }
}

void DrawingBatch::draw() {
  std::vector<std::string> queued;
  queued.swap(queued_json_);
  drawFigures(queued);
}

DrawingBatch* DrawingBatch::current() { return current_batch; }

cv::Scalar colormap(double fraction) {
  static const cv::Mat lookup = [] {
    cv::Mat ramp(1, 256, CV_8UC1), colours;
    for (int k = 0; k < 256; ++k) ramp.at<uchar>(0, k) = static_cast<uchar>(k);
    cv::applyColorMap(ramp, colours, cv::COLORMAP_VIRIDIS);
    return colours;
  }();
  const int k = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * 255.0));
  const cv::Vec3b c = lookup.at<cv::Vec3b>(0, k);
  return cv::Scalar(c[0], c[1], c[2]);
}

}  // namespace vine::plot
