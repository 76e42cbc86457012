// A small self-contained plotter for the study figures: log-log scatter panels with markers,
// error bars, connecting lines, a Pareto front and dashed reference lines, drawn anti-aliased
// on the CPU with a built-in bitmap of DejaVu Sans (16 px). No GL, no font files at run time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace saltation::plot {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
};

enum class Marker { kCircle, kSquare, kTriangleUp, kTriangleDown, kDiamond, kStar, kHexagon };

struct Point {
  double x = 0, y = 0;
  double y_lo = 0, y_hi = 0;  // an error bar from y_lo to y_hi when y_hi > y_lo
  std::string label;          // small text next to the marker ("" for none)
  bool label_below = false;   // the label right of and below the marker (else above)
};

struct Series {
  std::string name;            // legend entry ("" keeps it out of the legend)
  Color color;
  Marker marker = Marker::kCircle;
  bool open = false;           // outline only
  bool connect = true;         // a thin line through the points in the given order
  std::vector<Point> points;
};

struct Line {
  double value = 0;  // y of a horizontal line, x of a vertical one
  std::string label;
};

struct Panel {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  bool pareto = true;          // mark the Pareto front (lowest y for any x) of all points
  std::vector<Line> h_lines, v_lines;  // dashed grey lines with a label
  std::string note;            // one line under the title
};

struct Figure {
  std::string title;
  std::string subtitle;
  int width = 1600, height = 1200, columns = 2;
  std::vector<Panel> panels;
  std::vector<Series> legend;  // the figure's legend (markers and colours of the knobs)
};

/// Draws the figure; RGBA pixels, top row first.
std::vector<std::uint8_t> render(const Figure& figure);

/// Draws the figure and writes it as a PNG; throws std::runtime_error on failure.
void write_png(const std::string& path, const Figure& figure);

/// The points of `pts` (x > 0, y > 0) on the Pareto front: none has both a lower x and a lower
/// y. Returned in increasing x.
std::vector<Point> pareto_front(std::vector<Point> pts);

}  // namespace saltation::plot
