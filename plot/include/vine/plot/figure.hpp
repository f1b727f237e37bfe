#pragma once
// Figures as data: a Figure records its panels' series (lines, points, bars, shaded spans,
// markers, text) and save() writes them as JSON beside the figure (FIGURE.json, so a user
// can redraw it), then draws FIGURE.png and FIGURE.pdf with the one plotting module,
// python/vine_tools/figures.py (matplotlib from the project's .venv: legends, log axes,
// colour bars, a colour-blind-safe palette, layouts that do not cut titles).
//
// Colours: palette indices (kPalette, Okabe-Ito: 0 blue, 1 vermillion, 2 green, 3 purple,
// 4 orange, 5 sky blue, 6 yellow, 7 black; -1 = the next one), or for older callers an
// OpenCV BGR cv::Scalar (kept so those figures take the same path).
#include <cmath>
#include <deque>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

namespace vine::plot {

/// A closed interval; default-constructed it is empty and grows with include().
struct Range {
  double min = HUGE_VAL, max = -HUGE_VAL;
  void include(double v);
  bool valid() const { return max > min; }
};

/// Palette index of the grey used for references (5 % bands, nominal models).
inline constexpr int kGrey = 8;

struct LineStyle {
  std::string label;       // in the legend ("" = not in it)
  int colour = -1;         // palette index, -1 = next
  bool dashed = false;
  double width = 1.5;      // [pt]
};

class Panel {
 public:
  Panel(std::string title, std::string x_label, std::string y_label, Range x, Range y, bool equal_aspect);

  // ---- labelled series (the legend names them) ----
  Panel& line(const std::vector<double>& xs, const std::vector<double>& ys, const LineStyle& style);
  Panel& points(const std::vector<double>& xs, const std::vector<double>& ys, const std::string& label,
                int colour = -1, double size_pt = 4.0, const std::string& marker = "o");
  /// Points coloured by `values` on a colour bar (viridis) over [vmin, vmax]. Panels whose points
  /// name the same `colourbar_group` share one colour bar, beside the last of them (two views of
  /// one quantity: give them the same label, vmin and vmax).
  Panel& colouredPoints(const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<double>& values,
                        const std::string& colourbar_label, double vmin, double vmax, double size_pt = 2.0,
                        const std::string& colourbar_group = "");
  Panel& bars(const std::vector<double>& x_left, const std::vector<double>& heights, double width,
              const std::string& label, int colour = -1);
  Panel& span(double x0, double x1, const std::string& label);      // shaded x interval (calibration ...)
  Panel& vline(double x, const std::string& label, int colour = 7);  // a marked instant
  Panel& hline(double y, const std::string& label, int colour = kGrey);
  Panel& note(double x, double y, const std::string& text);          // text at data coordinates
  /// A picture under the data: `file_name`, a PNG beside the figure's JSON (a name, not a path:
  /// the figure and its data move together), its pixels centred on (0, 0) ... (width-1, height-1).
  Panel& image(const std::string& file_name, int width_px, int height_px);
  /// Image axes, as a camera sees: x = u to the right, y = v downwards, one unit per pixel, the
  /// panel's box over exactly the image (pixel centres 0 ... width-1, 0 ... height-1).
  Panel& imageAxes(int width_px, int height_px);
  Panel& logX();
  Panel& logY();
  /// A categorical x axis: ticks only at these positions, with these labels.
  Panel& xTicks(const std::vector<std::pair<double, std::string>>& ticks);

  // ---- the older drawing calls (BGR colours, pixel sizes), recorded the same way ----
  void scatter(double x, double y, const cv::Scalar& bgr, int radius_px = 1);
  void line(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& bgr, int thickness_px = 2);
  void bar(double x0, double x1, double height, const cv::Scalar& bgr);
  void text(double x, double y, const std::string& s, const cv::Scalar& bgr);

  /// The panel as JSON text (the schema: python/vine_tools/figures.py, docs/python.md).
  std::string json(int row, int col) const;

 private:
  struct Series {
    std::string kind;  // line, points, coloured_points, bars, span, vline, hline, text, image
    std::vector<double> x, y, values;
    std::vector<std::string> colours;  // per point (older scatter calls)
    std::string label, colour, marker, text, file, colourbar_group;
    bool dashed = false;
    double width = 1.5, size = 4.0, vmin = 0.0, vmax = 1.0;
  };
  struct State {
    std::string title, x_label, y_label;
    Range x, y;
    bool equal_aspect = false, log_x = false, log_y = false, image_axes = false;
    std::vector<std::pair<double, std::string>> x_ticks;
    int next_colour = 0;
    std::vector<Series> series;
  };
  std::string nextColour(int colour);
  Series& scatterGroup(double size_pt);

  // A handle: copies of a Panel (as `plot::Panel p = figure.panel(...)`) record into the same panel.
  std::shared_ptr<State> state_;
};

class Figure {
 public:
  /// `rows` x `cols` panels; a panel is about panel_width_px x panel_height_px at 100 dpi.
  Figure(int rows, int cols, int panel_width_px = 640, int panel_height_px = 520);
  Panel& panel(int row, int col, const std::string& title, const std::string& x_label, const std::string& y_label,
               Range x = {}, Range y = {}, bool equal_aspect = false);
  Figure& title(const std::string& suptitle);
  /// Writes STEM.json, then draws STEM.png and STEM.pdf (STEM = `png_path` without .png).
  /// Throws vine::InvalidInput naming the file on failure.
  void save(const std::string& png_path) const;

 private:
  struct Slot {
    int row, col;
    Panel panel;
  };
  int rows_, cols_, panel_width_px_, panel_height_px_;
  std::string title_;
  std::deque<Slot> panels_;
};

/// Draws the figures saved while it lives with one Python process instead of one per figure
/// (matplotlib's start-up, most of a small figure's cost, is paid once). While a batch is open
/// on this thread, Figure::save writes STEM.json and queues it; draw() draws the queue. A
/// command opens one around all the figures it writes; without a batch save() draws at once.
/// Batches nest: an inner one queues into its own list.
class DrawingBatch {
 public:
  DrawingBatch();
  /// Draws what is still queued, unless an exception is unwinding (then nothing is drawn:
  /// the command failed). A failure here is reported on stderr (a destructor must not throw).
  ~DrawingBatch();
  DrawingBatch(const DrawingBatch&) = delete;
  DrawingBatch& operator=(const DrawingBatch&) = delete;
  /// Draws every queued figure; throws vine::InvalidInput naming them if drawing fails.
  void draw();
  /// The batch open on this thread (nullptr if none).
  static DrawingBatch* current();

 private:
  friend class Figure;
  std::vector<std::string> queued_json_;
  DrawingBatch* enclosing_ = nullptr;
  int uncaught_at_open_ = 0;
};

/// A colour from the viridis map for a value in [0, 1] (BGR).
cv::Scalar colormap(double fraction);

}  // namespace vine::plot
