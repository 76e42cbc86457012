// The figures' plotter, for the sweeps and the accuracy study: panels of points with error bars,
// lines through them and labels beside them, dashed guide lines, a legend per panel where it
// hides the fewest points and lines, a figure legend, linear and logarithmic axes with round
// ticks (render/ticks.h). Drawn on the renderer's canvas (render/canvas.h): antialiased strokes,
// FreeType text. Without the renderer (SALTATION_RENDER=OFF) there are no PNGs, only the CSVs
// behind them.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace saltation::plot {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
};

enum class Marker {
  kNone,
  kCircle,
  kRing,  // a circle's outline, never filled: to ring points drawn after it
  kSquare,
  kTriangle,
  kTriangleDown,
  kDiamond,
  kStar,
  kHexagon
};

/// One data set: markers (with optional vertical error bars) and/or a line through the points.
struct Series {
  std::string label;  // legend entry; "" for none
  Color color;
  Marker marker = Marker::kCircle;
  bool hollow = false;      // outline markers only
  double marker_size = 11;  // px across
  double line_width = 0;    // px; 0: no line through the points
  double dash = 0;          // px; > 0 for a dashed line
  std::vector<double> x, y;
  std::vector<double> yerr;  // empty, or one half-length per point (NaN or 0: no bar)
  bool sets_range = true;    // false: left out of the automatic axis ranges (a fitted curve)
  /// Empty, or a short text per point ("" for none), put beside its marker where it covers the
  /// fewest other markers, lines and labels.
  std::vector<std::string> point_labels;
};

/// A fitted curve through `color`: a line of 2.2 px without markers (dashed when dash > 0), left
/// out of the axis ranges so that it never stretches them past the data.
Series fit_curve(Color color, double dash = 0);

/// One data set drawn as two series of one colour and marker: filled markers under the label (runs
/// that kept going, say) and open ones without a legend entry (runs that stopped).
struct FilledAndOpen {
  Series filled, open;
};
FilledAndOpen filled_and_open(const std::string& label, Color color, Marker marker);

struct Axis {
  std::string label;
  double min = std::numeric_limits<double>::quiet_NaN();  // NaN: from the data
  double max = std::numeric_limits<double>::quiet_NaN();
  bool log = false;
  std::vector<double> ticks;  // where the ticks go (empty: round values), e.g. the boxes' widths
};

/// The ticks of an axis over [lo, hi]: its own (those in the range), else round values (builds
/// with the renderer only).
std::vector<double> axis_ticks(const Axis& axis, double lo, double hi);

/// A dashed grey line across the panel; a label names it in the panel's legend.
struct Guide {
  double value = 0;  // x of a vertical line, y of a horizontal one
  std::string label;
};

struct Panel {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  std::vector<std::string> notes;  // caption lines under the x axis label
  std::vector<Guide> vlines, hlines;
  bool legend_right = false;  // try the right corners first for the legend (it goes where it
                              // covers the fewest data points, then the fewest lines)
};

/// Panels in rows of `columns`, from the top left, each width / columns x panel_height px, under
/// the figure's title, subtitle and legend when it has them.
struct Figure {
  int width = 1200;
  int panel_height = 760;
  int columns = 1;
  std::string title, subtitle;
  std::vector<Series> legend;  // entries (marker, line, label) in centred rows under the title
  std::vector<Panel> panels;
};

/// True when this build can write PNGs.
bool plotting_available();

/// Draws the figure into a PNG file; returns "" or what went wrong.
std::string write_png(const Figure& figure, const std::string& path);

}  // namespace saltation::plot
