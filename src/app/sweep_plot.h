// Plots of sweep results as PNG: panels of points with error bars, curves, a legend, nice ticks
// and labels. Drawn offscreen with the renderer's passes (antialiased strokes, FreeType text);
// without the renderer (SALTATION_RENDER=OFF) there are no PNGs, only the CSVs behind them.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace saltation::sweep {

struct PlotColor {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
};

enum class Marker { kNone, kCircle, kSquare, kTriangle, kDiamond };

/// One data set: markers (with optional vertical error bars) and/or a line through the points.
struct Series {
  std::string label;  // legend entry; "" for none
  PlotColor color;
  Marker marker = Marker::kCircle;
  bool hollow = false;      // outline markers only
  double marker_size = 11;  // px across
  double line_width = 0;    // px; 0: no line through the points
  double dash = 0;          // px; > 0 for a dashed line
  std::vector<double> x, y;
  std::vector<double> yerr;  // empty, or one half-length per point (NaN or 0: no bar)
  bool sets_range = true;    // false: left out of the automatic axis ranges (a fitted curve)
};

struct Axis {
  std::string label;
  double min = std::numeric_limits<double>::quiet_NaN();  // NaN: from the data
  double max = std::numeric_limits<double>::quiet_NaN();
  bool log = false;
};

struct Panel {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  std::vector<std::string> notes;  // caption lines under the x axis label
  std::vector<double> vlines;      // dashed grey vertical markers at these x
  bool legend_right = false;       // try the right corners first for the legend (it goes where
                                   // it covers the fewest data points)
};

/// Panels stacked from top to bottom, each width x panel_height px.
struct Figure {
  int width = 1200;
  int panel_height = 760;
  std::vector<Panel> panels;
};

/// True when this build can write PNGs.
bool plotting_available();

/// Draws the figure into a PNG file; returns "" or what went wrong.
std::string write_plot_png(const Figure& figure, const std::string& path);

/// Ticks of an axis from lo to hi: nice round values (1, 2, 5 x 10^k) for a linear axis, powers
/// of ten (and 2, 5 between them when there are few) for a logarithmic one.
std::vector<double> nice_ticks(double lo, double hi, bool log, int target = 6);

}  // namespace saltation::sweep
