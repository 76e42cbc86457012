#include "app/plot/plot.h"

#include <algorithm>
#include <memory>
#include <stdexcept>

#ifdef SALTATION_HAVE_RENDER
#include "render/canvas.h"
#include "render/ticks.h"
#endif

namespace saltation::plot {

Series fit_curve(Color color, double dash) {
  Series s;
  s.color = color;
  s.marker = Marker::kNone;
  s.line_width = 2.2;
  s.dash = dash;
  s.sets_range = false;
  return s;
}

FilledAndOpen filled_and_open(const std::string& label, Color color, Marker marker) {
  FilledAndOpen pair;
  pair.filled.label = label;
  pair.filled.color = pair.open.color = color;
  pair.filled.marker = pair.open.marker = marker;
  pair.open.hollow = true;
  return pair;
}

#ifndef SALTATION_HAVE_RENDER

bool plotting_available() {
  return false;
}
std::string write_png(const Figure&, const std::string&) {
  return "built without the renderer (SALTATION_RENDER=OFF): no PNG";
}

#else

bool plotting_available() {
  return true;
}

std::vector<double> axis_ticks(const Axis& axis, double lo, double hi) {
  if (axis.ticks.empty())
    return axis.log ? render::log_ticks(lo, hi) : render::round_ticks(lo, hi, 7);
  std::vector<double> in_range;
  for (double v : axis.ticks)
    if (v >= lo && v <= hi && (!axis.log || v > 0)) in_range.push_back(v);
  return in_range;
}

namespace {

using render::Align;
using render::Box;
using render::Canvas;
using render::Point;
using render::Rgba8;

Rgba8 rgba(Color c) {
  return {c.r, c.g, c.b, c.a};
}
Rgba8 darker(Color c, double f) {
  auto scale = [f](std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(v * f)); };
  return {scale(c.r), scale(c.g), scale(c.b), 255};
}
constexpr Rgba8 kInk{35, 35, 35, 255};
constexpr Rgba8 kGrid{228, 228, 228, 255};
constexpr Rgba8 kGuide{140, 140, 140, 255};
constexpr Rgba8 kWhite{255, 255, 255, 255};

// Text sizes (px).
constexpr int kTitle = 24, kLabel = 21, kTick = 18, kLegend = 18, kPointLabel = 16;

render::Marker shape(Marker m) {
  switch (m) {
    case Marker::kRing:
      return render::Marker::kRing;
    case Marker::kSquare:
      return render::Marker::kSquare;
    case Marker::kTriangle:
      return render::Marker::kTriangle;
    case Marker::kTriangleDown:
      return render::Marker::kTriangleDown;
    case Marker::kDiamond:
      return render::Marker::kDiamond;
    case Marker::kStar:
      return render::Marker::kStar;
    case Marker::kHexagon:
      return render::Marker::kHexagon;
    case Marker::kNone:
    case Marker::kCircle:
      break;
  }
  return render::Marker::kCircle;
}

void draw_marker(Canvas& canvas, const Series& s, Point at) {
  if (s.marker != Marker::kNone)
    canvas.marker(shape(s.marker), at, s.marker_size, rgba(s.color), s.hollow);
}

struct Mapper {
  double lo, hi, a, b;  // value range, pixel range
  bool log;
  double operator()(double v) const {
    const double f = log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo))
                         : (v - lo) / (hi - lo);
    return a + f * (b - a);
  }
};

// Range of an axis: the given limits, else the data padded by 5 % (a factor on a log axis).
void resolve_range(const Axis& axis, std::vector<double> values, double& lo, double& hi) {
  std::erase_if(values, [&](double v) { return !std::isfinite(v) || (axis.log && v <= 0); });
  double dlo =
      values.empty() ? (axis.log ? 1 : 0) : *std::min_element(values.begin(), values.end());
  double dhi =
      values.empty() ? (axis.log ? 10 : 1) : *std::max_element(values.begin(), values.end());
  if (axis.log) {
    if (dhi <= dlo) dlo /= 2, dhi *= 2;
    const double f = std::pow(dhi / dlo, 0.05);
    lo = std::isfinite(axis.min) ? axis.min : dlo / f;
    hi = std::isfinite(axis.max) ? axis.max : dhi * f;
  } else {
    if (dhi <= dlo) {
      const double w = dlo == 0 ? 1 : 0.1 * std::abs(dlo);
      dlo -= w, dhi += w;
    }
    const double span =
        (std::isfinite(axis.max) ? axis.max : dhi) - (std::isfinite(axis.min) ? axis.min : dlo);
    const double pad = 0.05 * (span > 0 ? span : dhi - dlo);
    lo = std::isfinite(axis.min) ? axis.min : dlo - pad;
    hi = std::isfinite(axis.max) ? axis.max : dhi + pad;
  }
  if (!(hi > lo)) hi = lo + 1;
}

// 2 to 9 times the powers of ten in [lo, hi], when `ticks` are the decades alone.
std::vector<double> minor_ticks(double lo, double hi, bool log, const std::vector<double>& ticks) {
  std::vector<double> minor;
  if (!log || ticks.size() < 2 || std::abs(ticks[1] / ticks[0] - 10) > 1e-6) return minor;
  for (int k = static_cast<int>(std::floor(std::log10(lo))); k < std::log10(hi); ++k)
    for (int m = 2; m <= 9; ++m) {
      const double v = m * std::pow(10.0, k);
      if (v >= lo && v <= hi) minor.push_back(v);
    }
  return minor;
}

// Liang-Barsky: clips the segment a-b to the rectangle; false when nothing is left.
bool clip(Point& a, Point& b, double x0, double y0, double x1, double y1) {
  double t0 = 0, t1 = 1;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a.x - x0, x1 - a.x, a.y - y0, y1 - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
  }
  if (t0 > t1) return false;
  const Point a0 = a;
  a = {a0.x + t0 * dx, a0.y + t0 * dy};
  b = {a0.x + t1 * dx, a0.y + t1 * dy};
  return true;
}

bool crosses(Point a, Point b, const Box& box) {
  return clip(a, b, box.left, box.top, box.right, box.bottom);
}

Box grown(const Box& b, double by) {
  return {b.left - by, b.top - by, b.right + by, b.bottom + by};
}

// A legend entry: a stroke sample and/or a marker, then the label, from x on the line at cy.
double legend_entry_width(Canvas& canvas, const Series& s) {
  return 62 + canvas.measure(s.label, kLegend);
}
void legend_entry(Canvas& canvas, const Series& s, double x, double cy) {
  if (s.line_width > 0)
    canvas.polyline({{x + 10, cy}, {x + 52, cy}}, s.line_width, rgba(s.color), s.dash > 0 ? 5 : 0);
  draw_marker(canvas, s, {x + 31, cy});
  canvas.text(s.label, {x + 62, cy + 0.36 * kLegend}, kLegend, kInk);
}

// What a panel has drawn where, so that the legend and the point labels go where they hide the
// least.
struct Occupied {
  struct Mark {
    Point at;
    double radius;  // px
  };
  std::vector<Mark> marks;
  std::vector<std::pair<Point, Point> > segments;
  std::vector<Box> labels;
  /// Markers whose centre is in the box.
  long points_in(const Box& box) const {
    return std::count_if(marks.begin(), marks.end(),
                         [&](const Mark& m) { return box.contains(m.at.x, m.at.y); });
  }
  /// Markers that reach into the box, but those centred at `except`.
  long marks_over(const Box& box, Point except) const {
    return std::count_if(marks.begin(), marks.end(), [&](const Mark& m) {
      if (std::hypot(m.at.x - except.x, m.at.y - except.y) < 1) return false;
      const double dx = std::max({box.left - m.at.x, 0.0, m.at.x - box.right});
      const double dy = std::max({box.top - m.at.y, 0.0, m.at.y - box.bottom});
      return std::hypot(dx, dy) < m.radius;
    });
  }
  /// The largest radius of the markers centred at p.
  double radius_at(Point p) const {
    double r = 0;
    for (const Mark& m : marks)
      if (std::hypot(m.at.x - p.x, m.at.y - p.y) < 1) r = std::max(r, m.radius);
    return r;
  }
  long segments_across(const Box& box) const {
    return std::count_if(segments.begin(), segments.end(),
                         [&](const auto& s) { return crosses(s.first, s.second, box); });
  }
  long labels_over(const Box& box) const {
    return std::count_if(labels.begin(), labels.end(),
                         [&](const Box& l) { return l.overlaps(box); });
  }
};

void draw_panel(Canvas& canvas, const Panel& panel, double x0, double top, double width,
                double height) {
  const double left = x0 + 118, right = x0 + width - 36;
  const double lh = canvas.metrics(kLegend).line_height + 4;
  // Notes go under the x axis label, as a caption, so they never hide data.
  const double caption = panel.notes.empty() ? 0 : lh * static_cast<double>(panel.notes.size()) + 6;
  const double ptop = top + 78, pbottom = top + height - 84 - caption;

  // Ranges.
  std::vector<double> xs;
  for (const Series& s : panel.series)
    if (s.sets_range) xs.insert(xs.end(), s.x.begin(), s.x.end());
  for (const Guide& g : panel.vlines) xs.push_back(g.value);
  double xlo, xhi;
  resolve_range(panel.x, xs, xlo, xhi);
  std::vector<double> ys;
  for (const Series& s : panel.series)
    for (std::size_t i = 0; s.sets_range && i < s.y.size(); ++i) {
      if (s.x[i] < xlo || s.x[i] > xhi) continue;
      const double e = i < s.yerr.size() && std::isfinite(s.yerr[i]) ? s.yerr[i] : 0;
      ys.push_back(s.y[i] - e);
      ys.push_back(s.y[i] + e);
      if (e > 0 && panel.y.log && s.y[i] - e <= 0) ys.back() = s.y[i] + e;
    }
  for (const Guide& g : panel.hlines) ys.push_back(g.value);
  double ylo, yhi;
  resolve_range(panel.y, ys, ylo, yhi);
  const Mapper X{xlo, xhi, left, right, panel.x.log}, Y{ylo, yhi, pbottom, ptop, panel.y.log};
  auto inside = [&](double px, double py) {
    return px >= left - 1 && px <= right + 1 && py >= ptop - 1 && py <= pbottom + 1;
  };
  auto mapped = [&](const Series& s, std::size_t i, Point& p) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) return false;
    if ((panel.x.log && s.x[i] <= 0) || (panel.y.log && s.y[i] <= 0)) return false;
    p = {X(s.x[i]), Y(s.y[i])};
    return true;
  };
  Occupied occupied;

  // Grid.
  const std::vector<double> xt = axis_ticks(panel.x, xlo, xhi), yt = axis_ticks(panel.y, ylo, yhi);
  for (double v : xt) canvas.line({X(v), ptop}, {X(v), pbottom}, 1.0, kGrid);
  for (double v : yt) canvas.line({left, Y(v)}, {right, Y(v)}, 1.0, kGrid);
  if (!panel.y.log && ylo < 0 && yhi > 0) canvas.line({left, Y(0)}, {right, Y(0)}, 1.2, kGuide);

  // Guides.
  for (const Guide& g : panel.vlines)
    if (g.value >= xlo && g.value <= xhi) {
      canvas.polyline({{X(g.value), ptop}, {X(g.value), pbottom}}, 1.4, kGuide, 6);
      occupied.segments.push_back({{X(g.value), ptop}, {X(g.value), pbottom}});
    }
  for (const Guide& g : panel.hlines)
    if (g.value >= ylo && g.value <= yhi) {
      canvas.polyline({{left, Y(g.value)}, {right, Y(g.value)}}, 1.4, kGuide, 6);
      occupied.segments.push_back({{left, Y(g.value)}, {right, Y(g.value)}});
    }

  // Data: lines first, then bars, then markers on top.
  for (const Series& s : panel.series) {
    if (s.line_width <= 0) continue;
    std::vector<Point> run;
    auto flush = [&] {
      if (run.size() >= 2) canvas.polyline(run, s.line_width, rgba(s.color), s.dash);
      for (std::size_t k = 1; k < run.size(); ++k)
        occupied.segments.push_back({run[k - 1], run[k]});
      run.clear();
    };
    for (std::size_t i = 0; i + 1 < s.x.size(); ++i) {
      Point a, b;
      if (!mapped(s, i, a) || !mapped(s, i + 1, b)) {
        flush();
        continue;
      }
      Point ca = a, cb = b;
      if (!clip(ca, cb, left, ptop, right, pbottom)) {
        flush();
        continue;
      }
      if (run.empty() || ca.x != a.x || ca.y != a.y) {
        flush();
        run.push_back(ca);
      }
      run.push_back(cb);
      if (cb.x != b.x || cb.y != b.y) flush();
    }
    flush();
  }
  for (const Series& s : panel.series) {
    for (std::size_t i = 0; i < s.yerr.size() && i < s.x.size(); ++i) {
      const double e = s.yerr[i];
      Point p;
      if (!(e > 0) || !mapped(s, i, p)) continue;
      double y0 = s.y[i] - e, y1 = s.y[i] + e;
      Point a{p.x, panel.y.log && y0 <= 0 ? pbottom + 10 : Y(y0)}, b{p.x, Y(y1)};
      if (!clip(a, b, left, ptop, right, pbottom)) continue;
      const Rgba8 c = rgba(s.color);
      canvas.line(a, b, 1.6, c);
      occupied.segments.push_back({a, b});
      const double cap = 0.45 * s.marker_size;
      if (inside(p.x, Y(y0)) && y0 > (panel.y.log ? 0 : -1e300))
        canvas.line({p.x - cap, Y(y0)}, {p.x + cap, Y(y0)}, 1.6, c);
      if (inside(p.x, Y(y1))) canvas.line({p.x - cap, Y(y1)}, {p.x + cap, Y(y1)}, 1.6, c);
    }
  }
  for (const Series& s : panel.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      Point p;
      if (!mapped(s, i, p) || !inside(p.x, p.y)) continue;
      draw_marker(canvas, s, p);
      if (s.marker != Marker::kNone) occupied.marks.push_back({p, 0.5 * s.marker_size});
    }
  }

  // Frame and ticks; on a log axis with only decades labelled, short ones at 2-9 x 10^k.
  for (double v : xt) canvas.line({X(v), pbottom}, {X(v), pbottom + 7}, 1.5, kInk);
  for (double v : yt) canvas.line({left - 7, Y(v)}, {left, Y(v)}, 1.5, kInk);
  for (double v : minor_ticks(xlo, xhi, panel.x.log, xt))
    canvas.line({X(v), pbottom}, {X(v), pbottom + 4}, 1.0, kInk);
  for (double v : minor_ticks(ylo, yhi, panel.y.log, yt))
    canvas.line({left - 4, Y(v)}, {left, Y(v)}, 1.0, kInk);
  canvas.polyline({{left, ptop}, {right, ptop}, {right, pbottom}, {left, pbottom}, {left, ptop}},
                  1.6, kInk);

  // The legend goes to the upper or lower corner that covers the fewest data points, then the
  // fewest lines (the upper ones first; legend_right says which side is tried first).
  std::vector<Series> entries;
  for (const Series& s : panel.series)
    if (!s.label.empty()) entries.push_back(s);
  for (const auto* guides : {&panel.vlines, &panel.hlines})
    for (const Guide& g : *guides)
      if (!g.label.empty()) {
        Series s;
        s.label = g.label;
        s.color = {kGuide.r, kGuide.g, kGuide.b, 255};
        s.marker = Marker::kNone;
        s.line_width = 1.4;
        s.dash = 6;
        entries.push_back(s);
      }
  Box legend_box{0, 0, 0, 0};
  if (!entries.empty()) {
    double w = 0;
    for (const Series& s : entries) w = std::max(w, legend_entry_width(canvas, s) + 12);
    const double h = lh * static_cast<double>(entries.size()) + 12;
    long best = -1;
    for (int c : panel.legend_right ? std::vector<int>{1, 0, 3, 2} : std::vector<int>{0, 1, 2, 3}) {
      const double bx = (c & 1) ? right - 12 - w : left + 12;
      const double by = (c & 2) ? pbottom - 12 - h : ptop + 12;
      const Box box{bx, by, bx + w, by + h};
      const long cost = 1000 * occupied.points_in(grown(box, 8)) + occupied.segments_across(box);
      if (best < 0 || cost < best) best = cost, legend_box = box;
    }
  }

  // Point labels: beside their marker, on the side that hides the least.
  struct Pending {
    std::string text;
    Point at;
    Rgba8 color;
  };
  std::vector<Pending> point_labels;
  const render::TextMetrics pm = canvas.metrics(kPointLabel);
  for (const Series& s : panel.series)
    for (std::size_t i = 0; i < s.point_labels.size() && i < s.x.size(); ++i) {
      Point p;
      if (s.point_labels[i].empty() || !mapped(s, i, p) || !inside(p.x, p.y)) continue;
      const std::string& text = s.point_labels[i];
      const double r = std::max(occupied.radius_at(p), 0.5 * s.marker_size) + 2;
      const Point candidates[] = {{p.x + r, p.y - 2},          {p.x + r, p.y + 2 + pm.ascent},
                                  {p.x - r, p.y - 2},          {p.x - r, p.y + 2 + pm.ascent},
                                  {p.x, p.y - r - pm.descent}, {p.x, p.y + r + pm.ascent}};
      const Align aligns[] = {Align::kLeft,  Align::kLeft,   Align::kRight,
                              Align::kRight, Align::kCenter, Align::kCenter};
      long best = -1;
      Box chosen;
      std::size_t pick = 0;
      for (std::size_t k = 0; k < std::size(candidates); ++k) {
        const Box box = canvas.text_box(text, candidates[k], kPointLabel, aligns[k]);
        const Box clear = grown(box, 1);
        const bool within =
            box.left >= left && box.right <= right && box.top >= ptop && box.bottom <= pbottom;
        const long cost = (within ? 0 : 10000) + (clear.overlaps(legend_box) ? 10000 : 0) +
                          100 * occupied.labels_over(clear) + 10 * occupied.marks_over(clear, p) +
                          3 * occupied.segments_across(clear);
        if (best < 0 || cost < best) best = cost, chosen = box, pick = k;
      }
      occupied.labels.push_back(chosen);
      point_labels.push_back({text, {chosen.left, candidates[pick].y}, darker(s.color, 0.75)});
    }
  for (const Pending& l : point_labels) canvas.text(l.text, l.at, kPointLabel, l.color);

  if (!entries.empty()) {
    const Box& b = legend_box;
    canvas.rect({b.left, b.top}, {b.right, b.bottom}, {255, 255, 255, 225});
    canvas.polyline({{b.left, b.top},
                     {b.right, b.top},
                     {b.right, b.bottom},
                     {b.left, b.bottom},
                     {b.left, b.top}},
                    1.0, {190, 190, 190, 255});
    for (std::size_t k = 0; k < entries.size(); ++k)
      legend_entry(canvas, entries[k], b.left, b.top + 6 + lh * (static_cast<double>(k) + 0.5));
  }

  // Text: ticks' values, title, axis names, notes.
  const double xstep = xt.size() > 1 && !panel.x.log ? xt[1] - xt[0] : 0,
               ystep = yt.size() > 1 && !panel.y.log ? yt[1] - yt[0] : 0;
  for (double v : xt)
    canvas.text(render::tick_label(v, xstep), {X(v), pbottom + 30}, kTick, kInk, Align::kCenter);
  for (double v : yt)
    canvas.text(render::tick_label(v, ystep), {left - 12, Y(v) + 0.36 * kTick}, kTick, kInk,
                Align::kRight);
  canvas.text(panel.title, {0.5 * (left + right), top + 34}, kTitle, kInk, Align::kCenter);
  canvas.text(panel.y.label, {x0 + 16, ptop - 16}, kLabel, kInk);
  canvas.text(panel.x.label, {0.5 * (left + right), pbottom + 66}, kLabel, kInk, Align::kCenter);
  for (std::size_t k = 0; k < panel.notes.size(); ++k)
    canvas.text(panel.notes[k], {left, pbottom + 100 + lh * static_cast<double>(k)}, kLegend, kInk);
}

// The figure's title, subtitle and legend (centred rows); returns their height.
double draw_header(Canvas& canvas, const Figure& figure, bool draw) {
  double y = 0;
  if (!figure.title.empty()) {
    y += 40;
    if (draw) canvas.text(figure.title, {0.5 * figure.width, y}, kTitle, kInk, Align::kCenter);
  }
  if (!figure.subtitle.empty()) {
    y += 28;
    if (draw)
      canvas.text(figure.subtitle, {0.5 * figure.width, y}, kLegend, {110, 110, 110, 255},
                  Align::kCenter);
  }
  if (figure.legend.empty()) return y > 0 ? y + 10 : 0;
  const double lh = canvas.metrics(kLegend).line_height + 8;
  std::vector<std::vector<const Series*> > rows(1);
  double row_width = 0;
  for (const Series& s : figure.legend) {
    const double w = legend_entry_width(canvas, s) + 26;
    if (row_width + w > figure.width - 80 && !rows.back().empty())
      rows.emplace_back(), row_width = 0;
    rows.back().push_back(&s);
    row_width += w;
  }
  y += 12;
  for (const auto& row : rows) {
    double w = 0;
    for (const Series* s : row) w += legend_entry_width(canvas, *s) + 26;
    double x = 0.5 * (figure.width - w);
    for (const Series* s : row) {
      if (draw) legend_entry(canvas, *s, x, y + 0.5 * lh);
      x += legend_entry_width(canvas, *s) + 26;
    }
    y += lh;
  }
  return y + 10;
}

}  // namespace

std::string write_png(const Figure& figure, const std::string& path) {
  try {
    const int columns = std::max(1, figure.columns);
    const int rows =
        static_cast<int>((std::max<std::size_t>(1, figure.panels.size()) + columns - 1) /
                         static_cast<std::size_t>(columns));
    // The header's height needs the fonts' measures, which need a canvas: a small one.
    const double header = [&] {
      Canvas probe(16, 16);
      return std::ceil(draw_header(probe, figure, false));
    }();
    // Even sizes, which every image and movie tool takes.
    const int width = figure.width & ~1;
    const int height = (static_cast<int>(header) + figure.panel_height * rows) & ~1;
    Canvas canvas(width, height);
    draw_header(canvas, figure, true);
    const double panel_width = static_cast<double>(width) / columns;
    for (std::size_t k = 0; k < figure.panels.size(); ++k)
      draw_panel(canvas, figure.panels[k], static_cast<double>(k % columns) * panel_width,
                 header + static_cast<double>(k / columns) * figure.panel_height, panel_width,
                 figure.panel_height);
    canvas.write_png(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

#endif

}  // namespace saltation::plot
