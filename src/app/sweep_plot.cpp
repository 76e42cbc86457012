#include "app/sweep_plot.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <stdexcept>

#ifdef SALTATION_HAVE_RENDER
#include "render/gl.h"
#include "render/gl_context.h"
#include "render/png_io.h"
#include "render/shape_pass.h"
#include "render/text_pass.h"
#endif

namespace saltation::sweep {

std::vector<double> nice_ticks(double lo, double hi, bool log, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  if (log) {
    if (lo <= 0) return ticks;
    const int k0 = static_cast<int>(std::floor(std::log10(lo))),
              k1 = static_cast<int>(std::ceil(std::log10(hi)));
    const bool few = k1 - k0 <= 2;
    for (int k = k0; k <= k1; ++k) {
      for (double m : few ? std::vector<double>{1, 2, 5} : std::vector<double>{1}) {
        const double v = m * std::pow(10.0, k);
        if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
      }
    }
    return ticks;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double v = first; v <= hi + 1e-9 * step; v += step)
    ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return ticks;
}

#ifndef SALTATION_HAVE_RENDER

bool plotting_available() {
  return false;
}
std::string write_plot_png(const Figure&, const std::string&) {
  return "built without the renderer (SALTATION_RENDER=OFF): no PNG";
}

#else

bool plotting_available() {
  return true;
}

namespace {

using render::Align;
using render::Point;
using render::Rgba8;
using render::ShapeBatch;
using render::TextPass;

Rgba8 rgba(PlotColor c) {
  return {c.r, c.g, c.b, c.a};
}
constexpr Rgba8 kInk{35, 35, 35, 255};
constexpr Rgba8 kGrid{228, 228, 228, 255};
constexpr Rgba8 kGuide{140, 140, 140, 255};

// A tick label: as many decimals as the step needs; a real minus sign.
std::string tick_label(double v, double step, bool log) {
  char buf[64];
  if (log) {
    const double e = std::log10(v);
    if (std::abs(e - std::round(e)) < 1e-9 && (e < -2 || e > 3)) {
      // 10 and a superscript exponent.
      static const char* const kSup[] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
      int k = static_cast<int>(std::lround(e));
      std::string s = "10";
      if (k < 0) s += "⁻", k = -k;
      const std::string digits = std::to_string(k);
      for (char d : digits) s += kSup[d - '0'];
      return s;
    }
    std::snprintf(buf, sizeof buf, "%g", v);
  } else {
    int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
    if (std::abs(step / std::pow(10.0, -decimals) - 2.5) < 1e-6) ++decimals;
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  }
  std::string s = buf;
  if (!s.empty() && s[0] == '-') s = "−" + s.substr(1);
  return s;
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

// Fills a convex polygon row by row (flat rectangles) and strokes its outline (antialiased).
void fill_convex(ShapeBatch& batch, const std::vector<Point>& poly, Rgba8 color) {
  double ymin = poly[0].y, ymax = poly[0].y;
  for (const Point& p : poly) ymin = std::min(ymin, p.y), ymax = std::max(ymax, p.y);
  for (double y = std::floor(ymin); y < ymax; y += 1) {
    const double yc = std::clamp(y + 0.5, ymin, ymax);
    double xa = 1e30, xb = -1e30;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Point& p = poly[i];
      const Point& q = poly[(i + 1) % poly.size()];
      if ((p.y <= yc && q.y >= yc) || (q.y <= yc && p.y >= yc)) {
        const double x =
            p.y == q.y ? std::min(p.x, q.x) : p.x + (yc - p.y) / (q.y - p.y) * (q.x - p.x);
        const double x2 = p.y == q.y ? std::max(p.x, q.x) : x;
        xa = std::min(xa, x), xb = std::max(xb, x2);
      }
    }
    if (xb > xa) batch.rect({xa, std::max(y, ymin)}, {xb, std::min(y + 1, ymax)}, color);
  }
}

std::vector<Point> marker_outline(Marker m, double cx, double cy, double size) {
  const double r = 0.5 * size;
  std::vector<Point> pts;
  switch (m) {
    case Marker::kCircle:
      for (int k = 0; k < 24; ++k) {
        const double a = 2 * M_PI * k / 24;
        pts.push_back({cx + r * std::cos(a), cy + r * std::sin(a)});
      }
      break;
    case Marker::kSquare: {
      const double s = 0.88 * r;
      pts = {{cx - s, cy - s}, {cx + s, cy - s}, {cx + s, cy + s}, {cx - s, cy + s}};
      break;
    }
    case Marker::kTriangle:
      pts = {{cx, cy - 1.15 * r}, {cx + 1.05 * r, cy + 0.75 * r}, {cx - 1.05 * r, cy + 0.75 * r}};
      break;
    case Marker::kDiamond:
      pts = {{cx, cy - 1.2 * r}, {cx + 0.9 * r, cy}, {cx, cy + 1.2 * r}, {cx - 0.9 * r, cy}};
      break;
    case Marker::kNone:
      break;
  }
  return pts;
}

void draw_marker(ShapeBatch& batch, Marker m, bool hollow, double cx, double cy, double size,
                 Rgba8 color) {
  std::vector<Point> pts = marker_outline(m, cx, cy, size);
  if (pts.empty()) return;
  if (hollow) {
    // A white inside, so a hollow marker reads as hollow over lines and bars.
    fill_convex(batch, marker_outline(m, cx, cy, size - 2), {255, 255, 255, 255});
  } else {
    fill_convex(batch, pts, color);
  }
  pts.push_back(pts.front());
  batch.polyline(pts, hollow ? 2.0 : 1.2, color);
}

struct Fonts {
  TextPass title{24}, label{21}, tick{18}, legend{18};
  void draw(int w, int h) {
    title.draw(w, h);
    label.draw(w, h);
    tick.draw(w, h);
    legend.draw(w, h);
  }
};

void draw_panel(const Panel& panel, double top, int width, int height, ShapeBatch& back,
                ShapeBatch& batch, ShapeBatch& front, Fonts& fonts) {
  const double left = 118, right = width - 36;
  // Notes go under the x axis label, as a caption, so they never hide data.
  const double caption =
      panel.notes.empty()
          ? 0
          : (fonts.legend.line_height() + 4) * static_cast<double>(panel.notes.size()) + 6;
  const double ptop = top + 78, pbottom = top + height - 84 - caption;
  // Ranges.
  std::vector<double> xs;
  for (const Series& s : panel.series)
    if (s.sets_range) xs.insert(xs.end(), s.x.begin(), s.x.end());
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
  double ylo, yhi;
  resolve_range(panel.y, ys, ylo, yhi);
  const Mapper X{xlo, xhi, left, right, panel.x.log}, Y{ylo, yhi, pbottom, ptop, panel.y.log};

  // Grid, ticks, frame.
  const std::vector<double> xt = nice_ticks(xlo, xhi, panel.x.log),
                            yt = nice_ticks(ylo, yhi, panel.y.log);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : xhi - xlo,
               ystep = yt.size() > 1 ? yt[1] - yt[0] : yhi - ylo;
  for (double v : xt) {
    const double px = X(v);
    back.line({px, ptop}, {px, pbottom}, 1.0, kGrid);
    front.line({px, pbottom}, {px, pbottom + 7}, 1.5, kInk);
    fonts.tick.add(tick_label(v, xstep, panel.x.log), px, pbottom + 30, kInk, Align::kCenter);
  }
  for (double v : yt) {
    const double py = Y(v);
    back.line({left, py}, {right, py}, 1.0, kGrid);
    front.line({left - 7, py}, {left, py}, 1.5, kInk);
    fonts.tick.add(tick_label(v, ystep, panel.y.log), left - 12, py + 0.36 * 18, kInk,
                   Align::kRight);
  }
  if (!panel.y.log && ylo < 0 && yhi > 0) back.line({left, Y(0)}, {right, Y(0)}, 1.2, kGuide);
  front.polyline({{left, ptop}, {right, ptop}, {right, pbottom}, {left, pbottom}, {left, ptop}},
                 1.6, kInk);
  fonts.title.add(panel.title, 0.5 * (left + right), top + 34, kInk, Align::kCenter);
  fonts.label.add(panel.y.label, 16, ptop - 16, kInk, Align::kLeft);
  fonts.label.add(panel.x.label, 0.5 * (left + right), pbottom + 66, kInk, Align::kCenter);

  for (double v : panel.vlines) {
    if (v < xlo || v > xhi) continue;
    batch.polyline({{X(v), ptop}, {X(v), pbottom}}, 1.4, kGuide, 6);
  }

  // Data: lines first, then bars, then markers on top.
  auto inside = [&](double px, double py) {
    return px >= left - 1 && px <= right + 1 && py >= ptop - 1 && py <= pbottom + 1;
  };
  auto mapped = [&](const Series& s, std::size_t i, Point& p) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) return false;
    if ((panel.x.log && s.x[i] <= 0) || (panel.y.log && s.y[i] <= 0)) return false;
    p = {X(s.x[i]), Y(s.y[i])};
    return true;
  };
  for (const Series& s : panel.series) {
    if (s.line_width <= 0) continue;
    std::vector<Point> run;
    auto flush = [&] {
      if (run.size() >= 2) batch.polyline(run, s.line_width, rgba(s.color), s.dash);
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
      batch.line(a, b, 1.6, c);
      const double cap = 0.45 * s.marker_size;
      if (inside(p.x, Y(y0)) && y0 > (panel.y.log ? 0 : -1e300))
        batch.line({p.x - cap, Y(y0)}, {p.x + cap, Y(y0)}, 1.6, c);
      if (inside(p.x, Y(y1))) batch.line({p.x - cap, Y(y1)}, {p.x + cap, Y(y1)}, 1.6, c);
    }
  }
  for (const Series& s : panel.series) {
    if (s.marker == Marker::kNone) continue;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      Point p;
      if (!mapped(s, i, p) || !inside(p.x, p.y)) continue;
      draw_marker(front, s.marker, s.hollow, p.x, p.y, s.marker_size, rgba(s.color));
    }
  }

  // Legend and notes.
  std::vector<const Series*> entries;
  for (const Series& s : panel.series)
    if (!s.label.empty()) entries.push_back(&s);
  const double lh = fonts.legend.line_height() + 4;
  auto box = [&](double x0, double y0, double w, double h) {
    front.rect({x0, y0}, {x0 + w, y0 + h}, {255, 255, 255, 225});
    front.polyline({{x0, y0}, {x0 + w, y0}, {x0 + w, y0 + h}, {x0, y0 + h}, {x0, y0}}, 1.0,
                   {190, 190, 190, 255});
  };
  // Each box goes to the free upper or lower corner that covers the fewest data points (the
  // upper ones first; legend_right says which side is tried first).
  std::vector<Point> occupied;
  for (const Series& s : panel.series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      Point p;
      if (mapped(s, i, p) && inside(p.x, p.y)) occupied.push_back(p);
    }
  std::vector<int> corners =
      panel.legend_right ? std::vector<int>{1, 0, 3, 2} : std::vector<int>{0, 1, 2, 3};
  auto place = [&](double w, double h) {
    int best = -1;
    long fewest = -1;
    double bx = 0, by = 0;
    for (int c : corners) {
      const double x0 = (c & 1) ? right - 12 - w : left + 12;
      const double y0 = (c & 2) ? pbottom - 12 - h : ptop + 12;
      const long n = std::count_if(occupied.begin(), occupied.end(), [&](const Point& p) {
        return p.x >= x0 - 8 && p.x <= x0 + w + 8 && p.y >= y0 - 8 && p.y <= y0 + h + 8;
      });
      if (best < 0 || n < fewest) best = c, fewest = n, bx = x0, by = y0;
    }
    std::erase(corners, best);
    return Point{bx, by};
  };
  if (!entries.empty()) {
    double tw = 0;
    for (const Series* s : entries) tw = std::max(tw, fonts.legend.measure(s->label));
    const double w = tw + 74, h = lh * static_cast<double>(entries.size()) + 12;
    const Point at = place(w, h);
    const double x0 = at.x, y0 = at.y;
    box(x0, y0, w, h);
    for (std::size_t k = 0; k < entries.size(); ++k) {
      const Series& s = *entries[k];
      const double cy = y0 + 6 + lh * (static_cast<double>(k) + 0.5);
      if (s.line_width > 0)
        front.polyline({{x0 + 10, cy}, {x0 + 52, cy}}, s.line_width, rgba(s.color),
                       s.dash > 0 ? 5 : 0);
      if (s.marker != Marker::kNone)
        draw_marker(front, s.marker, s.hollow, x0 + 31, cy, s.marker_size, rgba(s.color));
      fonts.legend.add(s.label, x0 + 62, cy + 0.36 * 18, kInk, Align::kLeft);
    }
  }
  for (std::size_t k = 0; k < panel.notes.size(); ++k)
    fonts.legend.add(panel.notes[k], left, pbottom + 100 + lh * static_cast<double>(k), kInk,
                     Align::kLeft);
}

}  // namespace

std::string write_plot_png(const Figure& figure, const std::string& path) {
  const int width = figure.width & ~1;
  const int height =
      (figure.panel_height * static_cast<int>(std::max<std::size_t>(1, figure.panels.size()))) & ~1;
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(width) * height * 4, 255);
  try {
    auto context = render::make_gl_context(width, height, pixels.data());
    {
      render::ShapePass shapes;
      Fonts fonts;
      ShapeBatch back, batch, front;
      for (std::size_t k = 0; k < figure.panels.size(); ++k)
        draw_panel(figure.panels[k], static_cast<double>(k) * figure.panel_height, width,
                   figure.panel_height, back, batch, front, fonts);
      glViewport(0, 0, width, height);
      glClearColor(1, 1, 1, 1);
      glClear(GL_COLOR_BUFFER_BIT);
      glEnable(GL_BLEND);
      glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      shapes.draw(back, width, height);
      shapes.draw(batch, width, height);
      shapes.draw(front, width, height);
      fonts.draw(width, height);
      context->finish();
      if (const GLenum error = glGetError(); error != GL_NO_ERROR)
        return "GL error " + std::to_string(error) + " drawing " + path;
    }
    render::write_png(path, pixels, width, height);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

#endif

}  // namespace saltation::sweep
