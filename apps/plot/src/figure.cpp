#include "vine/plot/figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"

namespace vine::plot {
namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200);
constexpr int kMarginLeft = 70, kMarginRight = 20, kMarginTop = 44, kMarginBottom = 50;

std::string tickLabel(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

double niceStep(double span) {
  const double raw = span / 5.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * magnitude >= raw) return m * magnitude;
  }
  return 10.0 * magnitude;
}

}  // namespace

void Range::include(double v) {
  if (!std::isfinite(v)) return;
  min = std::min(min, v);
  max = std::max(max, v);
}

Panel::Panel(cv::Mat region, std::string title, std::string x_label, std::string y_label,
             Range x, Range y, bool equal_aspect)
    : region_(region), x_(x), y_(y) {
  for (Range* r : {&x_, &y_}) {  // a single value or nothing: pad to a unit interval
    if (!r->valid()) *r = std::isfinite(r->min) ? Range{r->min - 0.5, r->min + 0.5} : Range{0, 1};
  }
  plot_area_ = cv::Rect(kMarginLeft, kMarginTop, region_.cols - kMarginLeft - kMarginRight,
                        region_.rows - kMarginTop - kMarginBottom);
  if (equal_aspect) {
    const double sx = plot_area_.width / (x_.max - x_.min);
    const double sy = plot_area_.height / (y_.max - y_.min);
    const double s = std::min(sx, sy);
    const double cx = 0.5 * (x_.min + x_.max), cy = 0.5 * (y_.min + y_.max);
    x_ = {cx - 0.5 * plot_area_.width / s, cx + 0.5 * plot_area_.width / s};
    y_ = {cy - 0.5 * plot_area_.height / s, cy + 0.5 * plot_area_.height / s};
  }
  drawFrame(title, x_label, y_label);
}

cv::Point Panel::toPixel(double x, double y) const {
  const double fx = (x - x_.min) / (x_.max - x_.min);
  const double fy = (y - y_.min) / (y_.max - y_.min);
  return {plot_area_.x + static_cast<int>(std::lround(fx * plot_area_.width)),
          plot_area_.y + plot_area_.height - static_cast<int>(std::lround(fy * plot_area_.height))};
}

void Panel::drawFrame(const std::string& title, const std::string& x_label,
                      const std::string& y_label) {
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double step_x = niceStep(x_.max - x_.min), step_y = niceStep(y_.max - y_.min);
  for (double v = std::ceil(x_.min / step_x) * step_x; v <= x_.max; v += step_x) {
    const cv::Point p = toPixel(v, y_.min);
    cv::line(region_, p, {p.x, plot_area_.y}, kGrey, 1);
    cv::putText(region_, tickLabel(v), {p.x - 14, p.y + 18}, font, 0.4, kBlack, 1, cv::LINE_AA);
  }
  for (double v = std::ceil(y_.min / step_y) * step_y; v <= y_.max; v += step_y) {
    const cv::Point p = toPixel(x_.min, v);
    cv::line(region_, p, {plot_area_.x + plot_area_.width, p.y}, kGrey, 1);
    cv::putText(region_, tickLabel(v), {4, p.y + 4}, font, 0.4, kBlack, 1, cv::LINE_AA);
  }
  cv::rectangle(region_, plot_area_, kBlack, 1);
  cv::putText(region_, title, {kMarginLeft, 18}, font, 0.55, kBlack, 1, cv::LINE_AA);
  cv::putText(region_, x_label, {plot_area_.x + plot_area_.width / 2 - 40, region_.rows - 12},
              font, 0.45, kBlack, 1, cv::LINE_AA);
  cv::putText(region_, y_label, {4, kMarginTop - 8}, font, 0.45, kBlack, 1, cv::LINE_AA);
}

void Panel::scatter(double x, double y, const cv::Scalar& bgr, int radius_px) {
  const cv::Point p = toPixel(x, y);
  if (!plot_area_.contains(p)) return;
  if (radius_px <= 1) {
    region_.at<cv::Vec3b>(p) = cv::Vec3b(bgr[0], bgr[1], bgr[2]);
  } else {
    cv::circle(region_, p, radius_px, bgr, cv::FILLED, cv::LINE_AA);
  }
}

void Panel::line(const std::vector<double>& xs, const std::vector<double>& ys,
                 const cv::Scalar& bgr, int thickness_px) {
  VINE_DEMAND(xs.size() == ys.size());
  cv::Mat plot_region = region_(plot_area_);
  const cv::Point offset(plot_area_.x, plot_area_.y);
  for (std::size_t k = 1; k < xs.size(); ++k) {
    cv::line(plot_region, toPixel(xs[k - 1], ys[k - 1]) - offset, toPixel(xs[k], ys[k]) - offset,
             bgr, thickness_px, cv::LINE_AA);
  }
}

void Panel::bar(double x0, double x1, double height, const cv::Scalar& bgr) {
  cv::Rect r(toPixel(x0, height), toPixel(x1, std::max(y_.min, 0.0)));
  cv::rectangle(region_, r & plot_area_, bgr, cv::FILLED);
}

void Panel::text(double x, double y, const std::string& s, const cv::Scalar& bgr) {
  cv::putText(region_, s, toPixel(x, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, bgr, 1, cv::LINE_AA);
}

Figure::Figure(int rows, int cols, int panel_width_px, int panel_height_px)
    : image_(rows * panel_height_px, cols * panel_width_px, CV_8UC3, cv::Scalar(255, 255, 255)),
      panel_width_px_(panel_width_px),
      panel_height_px_(panel_height_px) {}

Panel Figure::panel(int row, int col, const std::string& title, const std::string& x_label,
                    const std::string& y_label, Range x, Range y, bool equal_aspect) {
  cv::Mat region = image_(cv::Rect(col * panel_width_px_, row * panel_height_px_, panel_width_px_,
                                   panel_height_px_));
  return Panel(region, title, x_label, y_label, x, y, equal_aspect);
}

void Figure::save(const std::string& path) const {
  std::vector<uchar> png;
  if (!cv::imencode(".png", image_, png)) throw InvalidInput(path + ": PNG encoding failed");
  io::writeTextFileAtomically(path, std::string(png.begin(), png.end()));
}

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
