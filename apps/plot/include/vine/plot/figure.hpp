#pragma once
// Small PNG plotting on OpenCV's drawing (no plotting library in Debian fits a C++ CLI:
// matplot++ and sciplot are not packaged, and gnuplot would add a runtime process).
// A Figure is a grid of panels; each panel maps data coordinates to pixels with equal or
// free aspect, draws ticks, labels, scatter points, lines and bars.
#include <cmath>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vine::plot {

/// A closed interval; default-constructed it is empty and grows with include().
struct Range {
  double min = HUGE_VAL, max = -HUGE_VAL;
  void include(double v);
  bool valid() const { return max > min; }
};

class Panel {
 public:
  Panel(cv::Mat canvas_region, std::string title, std::string x_label, std::string y_label,
        Range x, Range y, bool equal_aspect);

  void scatter(double x, double y, const cv::Scalar& bgr, int radius_px = 1);
  void line(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& bgr,
            int thickness_px = 2);
  void bar(double x0, double x1, double height, const cv::Scalar& bgr);
  void text(double x, double y, const std::string& s, const cv::Scalar& bgr);
  cv::Point toPixel(double x, double y) const;

 private:
  void drawFrame(const std::string& title, const std::string& x_label, const std::string& y_label);

  cv::Mat region_;
  Range x_, y_;
  cv::Rect plot_area_;
};

class Figure {
 public:
  Figure(int rows, int cols, int panel_width_px = 640, int panel_height_px = 520);
  Panel panel(int row, int col, const std::string& title, const std::string& x_label,
              const std::string& y_label, Range x, Range y, bool equal_aspect = false);
  /// Writes the PNG atomically; throws vine::InvalidInput naming the file on failure.
  void save(const std::string& path) const;
  cv::Mat& image() { return image_; }

 private:
  cv::Mat image_;
  int panel_width_px_, panel_height_px_;
};

/// A colour from the viridis-like map for a value in [0, 1].
cv::Scalar colormap(double fraction);

}  // namespace vine::plot
