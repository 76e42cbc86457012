// The study's plotter: a CPU canvas with anti-aliased lines and markers (coverage from the
// distance to the shape, or 4 x 4 supersampling for polygons) and text from a built-in glyph
// table. The table at the end of this file is DejaVu Sans (assets/fonts/DejaVuSans.ttf, see
// assets/fonts for its licence) rasterised once by FreeType at 16 px with light hinting, stored
// as one hex digit of coverage (0-f) per pixel: the app does not see the renderer's FreeType.
#include "app/plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>

#ifdef SALTATION_HAVE_RENDER
#include "render/png_io.h"
#endif

namespace saltation::plot {
namespace {

// ---------------------------------------------------------------------------------------------
// Glyphs.

struct Glyph {
  unsigned code;
  int advance, left, top;  // px: pen advance, pen to bitmap left, baseline up to bitmap top
  int width, height;       // px
  const char* alpha;       // width * height hex digits, rows top first
};
extern const Glyph kGlyphs[];
extern const int kGlyphCount;
constexpr int kAscent = 15, kDescent = 4, kLineHeight = 19;

const Glyph* find_glyph(unsigned code) {
  for (int k = 0; k < kGlyphCount; ++k)
    if (kGlyphs[k].code == code) return &kGlyphs[k];
  return code == '?' ? nullptr : find_glyph('?');
}

// UTF-8 to code points (the table holds ASCII and U+00B1; anything else draws as '?').
std::vector<unsigned> decode(const std::string& s) {
  std::vector<unsigned> out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      out.push_back(c);
      i += 1;
    } else if ((c & 0xE0) == 0xC0 && i + 1 < s.size()) {
      out.push_back(((c & 0x1Fu) << 6) | (static_cast<unsigned char>(s[i + 1]) & 0x3Fu));
      i += 2;
    } else {
      out.push_back('?');
      i += 1;
      while (i < s.size() && (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80) ++i;
    }
  }
  return out;
}

int text_width(const std::string& s) {
  int w = 0;
  for (unsigned c : decode(s))
    if (const Glyph* g = find_glyph(c)) w += g->advance;
  return w;
}

int hex(char c) {
  return c <= '9' ? c - '0' : c - 'a' + 10;
}

// ---------------------------------------------------------------------------------------------
// The canvas.

struct Canvas {
  int w, h;
  std::vector<std::uint8_t> px;
  Canvas(int width, int height) : w(width), h(height), px(4 * width * height, 255) {}

  void blend(int x, int y, Color c, double a) {
    if (x < 0 || y < 0 || x >= w || y >= h || a <= 0) return;
    a = std::min(a, 1.0);
    std::uint8_t* p = &px[4 * (static_cast<std::size_t>(y) * w + x)];
    p[0] = static_cast<std::uint8_t>(std::lround(p[0] + (c.r - p[0]) * a));
    p[1] = static_cast<std::uint8_t>(std::lround(p[1] + (c.g - p[1]) * a));
    p[2] = static_cast<std::uint8_t>(std::lround(p[2] + (c.b - p[2]) * a));
  }

  void fill_rect(double x0, double y0, double x1, double y1, Color c) {
    for (int y = static_cast<int>(std::floor(y0)); y < static_cast<int>(std::ceil(y1)); ++y)
      for (int x = static_cast<int>(std::floor(x0)); x < static_cast<int>(std::ceil(x1)); ++x) {
        const double cx = std::min(x + 1.0, x1) - std::max<double>(x, x0);
        const double cy = std::min(y + 1.0, y1) - std::max<double>(y, y0);
        blend(x, y, c, std::max(0.0, cx) * std::max(0.0, cy));
      }
  }

  // A segment of the given width, coverage from the distance of each pixel centre to it.
  void line(double x0, double y0, double x1, double y1, double width, Color c, double alpha = 1) {
    const double r = 0.5 * width;
    const int xa = static_cast<int>(std::floor(std::min(x0, x1) - r - 1));
    const int xb = static_cast<int>(std::ceil(std::max(x0, x1) + r + 1));
    const int ya = static_cast<int>(std::floor(std::min(y0, y1) - r - 1));
    const int yb = static_cast<int>(std::ceil(std::max(y0, y1) + r + 1));
    const double dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
    for (int y = std::max(ya, 0); y <= std::min(yb, h - 1); ++y)
      for (int x = std::max(xa, 0); x <= std::min(xb, w - 1); ++x) {
        const double px_ = x + 0.5, py = y + 0.5;
        double t = len2 > 0 ? ((px_ - x0) * dx + (py - y0) * dy) / len2 : 0;
        t = std::clamp(t, 0.0, 1.0);
        const double d = std::hypot(px_ - (x0 + t * dx), py - (y0 + t * dy));
        blend(x, y, c, alpha * std::clamp(r + 0.5 - d, 0.0, 1.0));
      }
  }

  void dashed(double x0, double y0, double x1, double y1, double width, Color c, double on = 7,
              double off = 5) {
    const double len = std::hypot(x1 - x0, y1 - y0);
    if (len <= 0) return;
    const double ux = (x1 - x0) / len, uy = (y1 - y0) / len;
    for (double s = 0; s < len; s += on + off) {
      const double e = std::min(len, s + on);
      line(x0 + ux * s, y0 + uy * s, x0 + ux * e, y0 + uy * e, width, c);
    }
  }

  void disc(double cx, double cy, double r, Color c) {
    for (int y = static_cast<int>(cy - r - 1); y <= static_cast<int>(cy + r + 1); ++y)
      for (int x = static_cast<int>(cx - r - 1); x <= static_cast<int>(cx + r + 1); ++x)
        blend(x, y, c, std::clamp(r + 0.5 - std::hypot(x + 0.5 - cx, y + 0.5 - cy), 0.0, 1.0));
  }
  void ring(double cx, double cy, double r, double width, Color c) {
    for (int y = static_cast<int>(cy - r - width - 1); y <= static_cast<int>(cy + r + width + 1); ++y)
      for (int x = static_cast<int>(cx - r - width - 1); x <= static_cast<int>(cx + r + width + 1);
           ++x) {
        const double d = std::abs(std::hypot(x + 0.5 - cx, y + 0.5 - cy) - r);
        blend(x, y, c, std::clamp(0.5 * width + 0.5 - d, 0.0, 1.0));
      }
  }

  // A filled polygon (even-odd rule), 4 x 4 samples per pixel.
  void polygon(const std::vector<std::array<double, 2>>& v, Color c) {
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto& p : v) {
      x0 = std::min(x0, p[0]), x1 = std::max(x1, p[0]);
      y0 = std::min(y0, p[1]), y1 = std::max(y1, p[1]);
    }
    for (int y = static_cast<int>(std::floor(y0)); y <= static_cast<int>(std::ceil(y1)); ++y)
      for (int x = static_cast<int>(std::floor(x0)); x <= static_cast<int>(std::ceil(x1)); ++x) {
        int inside = 0;
        for (int sy = 0; sy < 4; ++sy)
          for (int sx = 0; sx < 4; ++sx) {
            const double px_ = x + (sx + 0.5) / 4, py = y + (sy + 0.5) / 4;
            bool in = false;
            for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
              if ((v[i][1] > py) != (v[j][1] > py) &&
                  px_ < (v[j][0] - v[i][0]) * (py - v[i][1]) / (v[j][1] - v[i][1]) + v[i][0])
                in = !in;
            }
            inside += in;
          }
        blend(x, y, c, inside / 16.0);
      }
  }
  void outline(const std::vector<std::array<double, 2>>& v, double width, Color c) {
    for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++)
      line(v[j][0], v[j][1], v[i][0], v[i][1], width, c);
  }

  // Text with its baseline at y; vertical text reads from bottom to top, its baseline at x.
  void text(const std::string& s, double x, double y, Color c, int align = 0, bool vertical = false,
            bool bold = false) {
    const int width = text_width(s);
    double pen = -(align == 0 ? 0 : align == 1 ? 0.5 * width : width);
    const int ox = static_cast<int>(std::lround(x)), oy = static_cast<int>(std::lround(y));
    int p = static_cast<int>(std::lround(pen));
    for (unsigned code : decode(s)) {
      const Glyph* g = find_glyph(code);
      if (!g) continue;
      for (int r = 0; r < g->height; ++r)
        for (int k = 0; k < g->width; ++k) {
          const double a = hex(g->alpha[r * g->width + k]) / 15.0;
          if (a <= 0) continue;
          const int gx = p + g->left + k, gy = r - g->top;  // right of the pen, down from baseline
          for (int b = 0; b <= (bold ? 1 : 0); ++b) {
            if (vertical)
              blend(ox + gy, oy - gx - b, c, a);
            else
              blend(ox + gx + b, oy + gy, c, a);
          }
        }
      p += g->advance;
    }
  }
};

Color darker(Color c, double f = 0.65) {
  return {static_cast<std::uint8_t>(c.r * f), static_cast<std::uint8_t>(c.g * f),
          static_cast<std::uint8_t>(c.b * f)};
}

const Color kBlack{0, 0, 0}, kWhite{255, 255, 255}, kGrid{228, 228, 228}, kAxis{60, 60, 60},
    kGrey{120, 120, 120};

std::vector<std::array<double, 2>> marker_shape(Marker m, double cx, double cy, double r) {
  std::vector<std::array<double, 2>> v;
  auto regular = [&](int n, double radius, double phase) {
    for (int k = 0; k < n; ++k) {
      const double a = phase + 2 * M_PI * k / n;
      v.push_back({cx + radius * std::cos(a), cy - radius * std::sin(a)});
    }
  };
  switch (m) {
    case Marker::kSquare:
      regular(4, r * 1.15, M_PI / 4);
      break;
    case Marker::kDiamond:
      regular(4, r * 1.3, M_PI / 2);
      break;
    case Marker::kTriangleUp:
      regular(3, r * 1.35, M_PI / 2);
      for (auto& p : v) p[1] += 0.3 * r;
      break;
    case Marker::kTriangleDown:
      regular(3, r * 1.35, -M_PI / 2);
      for (auto& p : v) p[1] -= 0.3 * r;
      break;
    case Marker::kHexagon:
      regular(6, r * 1.1, 0);
      break;
    case Marker::kStar:
      for (int k = 0; k < 10; ++k) {
        const double a = M_PI / 2 + M_PI * k / 5, radius = k % 2 ? 0.6 * r : 1.6 * r;
        v.push_back({cx + radius * std::cos(a), cy - radius * std::sin(a)});
      }
      break;
    case Marker::kCircle:
      break;
  }
  return v;
}

void draw_marker(Canvas& cv, Marker m, bool open, double cx, double cy, double r, Color c) {
  if (m == Marker::kCircle) {
    if (open) {
      cv.disc(cx, cy, r, kWhite);
      cv.ring(cx, cy, r - 0.5, 2.0, c);
    } else {
      cv.disc(cx, cy, r, c);
      cv.ring(cx, cy, r, 1.0, darker(c));
    }
    return;
  }
  const auto v = marker_shape(m, cx, cy, r);
  cv.polygon(v, open ? kWhite : c);
  cv.outline(v, open ? 2.0 : 1.0, open ? c : darker(c));
}

// ---------------------------------------------------------------------------------------------
// Axes.

struct Range {
  double lo = 0, hi = 1;  // log10
};

Range log_range(std::vector<double> values) {
  double lo = 1e300, hi = -1e300;
  for (double v : values) {
    if (!(v > 0) || !std::isfinite(v)) continue;
    lo = std::min(lo, std::log10(v));
    hi = std::max(hi, std::log10(v));
  }
  if (lo > hi) return {-1, 1};
  if (hi - lo < 1.0) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5, hi = mid + 0.5;
  }
  const double pad = 0.06 * (hi - lo);
  return {lo - pad, hi + pad};
}

std::string tick_label(double v) {
  const int e = static_cast<int>(std::lround(std::floor(std::log10(v) + 1e-9)));
  char buf[32];
  if (e >= -3 && e <= 4)
    std::snprintf(buf, sizeof buf, "%g", v);
  else
    std::snprintf(buf, sizeof buf, "%ge%d", std::round(v / std::pow(10.0, e) * 100) / 100, e);
  return buf;
}

struct Frame {
  double x0, y0, x1, y1;  // plot area in px
  Range rx, ry;
  double px(double x) const { return x0 + (std::log10(x) - rx.lo) / (rx.hi - rx.lo) * (x1 - x0); }
  double py(double y) const { return y1 - (std::log10(y) - ry.lo) / (ry.hi - ry.lo) * (y1 - y0); }
  bool inside_x(double x) const { return x > 0 && std::log10(x) >= rx.lo && std::log10(x) <= rx.hi; }
  bool inside_y(double y) const { return y > 0 && std::log10(y) >= ry.lo && std::log10(y) <= ry.hi; }
};

// Tick positions and whether each is labelled: decades, and 2 and 5 when a range is short.
std::vector<std::pair<double, bool>> ticks(Range r) {
  std::vector<std::pair<double, bool>> out;
  const bool short_range = r.hi - r.lo < 2.1;
  for (int d = static_cast<int>(std::floor(r.lo)); d <= static_cast<int>(std::ceil(r.hi)); ++d)
    for (int k = 1; k <= 9; ++k) {
      const double v = k * std::pow(10.0, d), l = std::log10(v);
      if (l < r.lo || l > r.hi) continue;
      out.push_back({v, k == 1 || (short_range && (k == 2 || k == 5))});
    }
  return out;
}

void draw_panel(Canvas& cv, const Panel& p, double bx, double by, double bw, double bh) {
  std::vector<double> xs, ys;
  for (const Series& s : p.series)
    for (const Point& q : s.points) {
      xs.push_back(q.x);
      ys.push_back(q.y);
      if (q.y_hi > q.y_lo) ys.push_back(q.y_hi), ys.push_back(q.y_lo);
    }
  for (const Line& l : p.h_lines) ys.push_back(l.value);
  for (const Line& l : p.v_lines) xs.push_back(l.value);
  Frame f{bx + 92, by + 58, bx + bw - 24, by + bh - 58, log_range(xs), log_range(ys)};

  // Title, note, frame, grid.
  cv.text(p.title, 0.5 * (f.x0 + f.x1), by + 22, kBlack, 1, false, true);
  if (!p.note.empty()) cv.text(p.note, 0.5 * (f.x0 + f.x1), by + 44, kGrey, 1);
  for (const auto& [v, labelled] : ticks(f.rx)) {
    const double x = f.px(v);
    if (labelled) cv.line(x, f.y0, x, f.y1, 1, kGrid);
    cv.line(x, f.y1, x, f.y1 + (labelled ? 7 : 4), 1, kAxis);
    if (labelled) cv.text(tick_label(v), x, f.y1 + 24, kAxis, 1);
  }
  for (const auto& [v, labelled] : ticks(f.ry)) {
    const double y = f.py(v);
    if (labelled) cv.line(f.x0, y, f.x1, y, 1, kGrid);
    cv.line(f.x0 - (labelled ? 7 : 4), y, f.x0, y, 1, kAxis);
    if (labelled) cv.text(tick_label(v), f.x0 - 10, y + 5, kAxis, 2);
  }
  cv.line(f.x0, f.y0, f.x1, f.y0, 1, kAxis);
  cv.line(f.x0, f.y1, f.x1, f.y1, 1, kAxis);
  cv.line(f.x0, f.y0, f.x0, f.y1, 1, kAxis);
  cv.line(f.x1, f.y0, f.x1, f.y1, 1, kAxis);
  cv.text(p.x_label, 0.5 * (f.x0 + f.x1), f.y1 + 46, kBlack, 1);
  cv.text(p.y_label, bx + 22, 0.5 * (f.y0 + f.y1), kBlack, 1, true);

  for (const Line& l : p.h_lines) {
    if (!f.inside_y(l.value)) continue;
    const double y = f.py(l.value);
    cv.dashed(f.x0, y, f.x1, y, 1.5, kGrey);
    cv.text(l.label, f.x1 - 6, y - 6, kGrey, 2);
  }
  for (const Line& l : p.v_lines) {
    if (!f.inside_x(l.value)) continue;
    const double x = f.px(l.value);
    cv.dashed(x, f.y0, x, f.y1, 1.5, kGrey);
    cv.text(l.label, x - 6, f.y0 + 8, kGrey, 2, true);
  }

  // Pareto front first, under the markers.
  if (p.pareto) {
    std::vector<Point> all;
    for (const Series& s : p.series)
      for (const Point& q : s.points) all.push_back(q);
    const std::vector<Point> front = pareto_front(all);
    for (std::size_t i = 1; i < front.size(); ++i)
      cv.dashed(f.px(front[i - 1].x), f.py(front[i - 1].y), f.px(front[i].x), f.py(front[i].y),
                2.0, Color{30, 30, 30}, 9, 5);
    for (const Point& q : front) cv.ring(f.px(q.x), f.py(q.y), 11, 2.0, Color{30, 30, 30});
  }

  const double r = 6;
  for (const Series& s : p.series) {
    if (s.connect)
      for (std::size_t i = 1; i < s.points.size(); ++i) {
        const Point &a = s.points[i - 1], &b = s.points[i];
        if (a.x > 0 && a.y > 0 && b.x > 0 && b.y > 0)
          cv.line(f.px(a.x), f.py(a.y), f.px(b.x), f.py(b.y), 1.5, s.color, 0.55);
      }
    for (const Point& q : s.points) {
      if (!(q.x > 0 && q.y > 0) || q.y_hi <= q.y_lo) continue;
      const double x = f.px(q.x);
      const double top = f.py(q.y_hi);
      const double bottom = q.y_lo > 0 && f.inside_y(q.y_lo) ? f.py(q.y_lo) : f.y1;
      cv.line(x, top, x, bottom, 1.5, darker(s.color, 0.8));
      cv.line(x - 4, top, x + 4, top, 1.5, darker(s.color, 0.8));
      if (bottom < f.y1) cv.line(x - 4, bottom, x + 4, bottom, 1.5, darker(s.color, 0.8));
    }
  }
  for (const Series& s : p.series)
    for (const Point& q : s.points) {
      if (!(q.x > 0 && q.y > 0)) continue;
      draw_marker(cv, s.marker, s.open, f.px(q.x), f.py(q.y), r, s.color);
    }
  for (const Series& s : p.series)
    for (const Point& q : s.points)
      if (q.x > 0 && q.y > 0 && !q.label.empty())
        cv.text(q.label, f.px(q.x) + 9, f.py(q.y) + (q.label_below ? 19 : -7), darker(s.color, 0.75));
}

// ---------------------------------------------------------------------------------------------
// A PNG without libpng (builds without the renderer): stored (uncompressed) deflate blocks.

std::uint32_t crc32(const std::uint8_t* p, std::size_t n, std::uint32_t c = 0) {
  c = ~c;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

[[maybe_unused]] void write_stored_png(const std::string& path, const std::vector<std::uint8_t>& rgba,
                                       int w, int h) {
  std::vector<std::uint8_t> raw;  // filter byte 0, then RGB, per row
  for (int y = 0; y < h; ++y) {
    raw.push_back(0);
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) raw.push_back(rgba[4 * (static_cast<std::size_t>(y) * w + x) + c]);
  }
  std::vector<std::uint8_t> z = {0x78, 0x01};
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t v : raw) a = (a + v) % 65521, b = (b + a) % 65521;
  for (std::size_t off = 0; off < raw.size() || off == 0; off += 65535) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - off);
    z.push_back(off + n >= raw.size() ? 1 : 0);
    for (std::size_t v : {n & 0xFF, n >> 8, ~n & 0xFF, (~n >> 8) & 0xFF})
      z.push_back(static_cast<std::uint8_t>(v));
    z.insert(z.end(), raw.begin() + static_cast<long>(off), raw.begin() + static_cast<long>(off + n));
    if (n == 0) break;
  }
  const std::uint32_t adler = (b << 16) | a;
  for (int s = 24; s >= 0; s -= 8) z.push_back((adler >> s) & 0xFF);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path);
  auto be32 = [&](std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out.put(static_cast<char>((v >> s) & 0xFF));
  };
  auto chunk = [&](const char* type, const std::vector<std::uint8_t>& data) {
    be32(static_cast<std::uint32_t>(data.size()));
    std::vector<std::uint8_t> td(type, type + 4);
    td.insert(td.end(), data.begin(), data.end());
    out.write(reinterpret_cast<const char*>(td.data()), static_cast<long>(td.size()));
    be32(crc32(td.data(), td.size()));
  };
  const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  out.write(reinterpret_cast<const char*>(sig), 8);
  std::vector<std::uint8_t> ihdr;
  for (std::uint32_t v : {static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h)})
    for (int s = 24; s >= 0; s -= 8) ihdr.push_back((v >> s) & 0xFF);
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8-bit RGB
  chunk("IHDR", ihdr);
  chunk("IDAT", z);
  chunk("IEND", {});
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace

std::vector<Point> pareto_front(std::vector<Point> pts) {
  pts.erase(std::remove_if(pts.begin(), pts.end(),
                           [](const Point& p) { return !(p.x > 0 && p.y > 0); }),
            pts.end());
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  std::vector<Point> front;
  double best = std::numeric_limits<double>::infinity();
  for (const Point& p : pts)
    if (p.y < best) {
      front.push_back(p);
      best = p.y;
    }
  return front;
}

std::vector<std::uint8_t> render(const Figure& fig) {
  Canvas cv(fig.width, fig.height);
  cv.text(fig.title, 0.5 * fig.width, 30, kBlack, 1, false, true);
  double y = 30;
  if (!fig.subtitle.empty()) {
    y += 22;
    cv.text(fig.subtitle, 0.5 * fig.width, y, kGrey, 1);
  }
  // Legend: marker and name, laid out in centred rows.
  y += 30;
  std::vector<std::vector<const Series*>> rows(1);
  double row_width = 0;
  const double max_width = fig.width - 80;
  auto entry_width = [](const Series& s) { return 30.0 + text_width(s.name) + 26; };
  for (const Series& s : fig.legend) {
    if (row_width + entry_width(s) > max_width && !rows.back().empty()) {
      rows.emplace_back();
      row_width = 0;
    }
    rows.back().push_back(&s);
    row_width += entry_width(s);
  }
  for (const auto& row : rows) {
    double w = 0;
    for (const Series* s : row) w += entry_width(*s);
    double x = 0.5 * (fig.width - w);
    for (const Series* s : row) {
      if (s->connect) cv.line(x, y - 5, x + 22, y - 5, 1.5, s->color, 0.55);
      draw_marker(cv, s->marker, s->open, x + 11, y - 5, 6, s->color);
      cv.text(s->name, x + 30, y, kBlack);
      x += entry_width(*s);
    }
    y += kLineHeight + 6;
  }
  const int cols = std::max(1, fig.columns);
  const int nrows = static_cast<int>((fig.panels.size() + cols - 1) / cols);
  const double top = y, pw = static_cast<double>(fig.width) / cols;
  const double ph = (fig.height - top) / std::max(1, nrows);
  for (std::size_t k = 0; k < fig.panels.size(); ++k) {
    const int c = static_cast<int>(k % cols), r = static_cast<int>(k / cols);
    draw_panel(cv, fig.panels[k], c * pw, top + r * ph, pw, ph);
  }
  return cv.px;
}

void write_png(const std::string& path, const Figure& fig) {
  const std::vector<std::uint8_t> px = render(fig);
#ifdef SALTATION_HAVE_RENDER
  render::write_png(path, px, fig.width, fig.height);
#else
  write_stored_png(path, px, fig.width, fig.height);
#endif
}

namespace {
// clang-format off
const Glyph kGlyphs[] = {
    {32, 5, 0, 0, 0, 0, ""},
    {33, 6, 2, 12, 2, 12, "9f9f9f9f9f8f8e6c00009f9f"},
    {34, 7, 1, 12, 5, 5, "7d08c7d08c7d08c7d08c25034"},
    {35, 13, 1, 12, 12, 12, "00005e00c70000008b00f4000000b803f1000000e506d0000dfffffffff30238d33e7331000a902f2000000e505e0000cfffffffff40238d33e7331000a902f2000000e406c00000"},
    {36, 10, 1, 12, 8, 15, "000660000006600005ceeda15f7784829c0660008e3660001cfec6100039cee3000661db000660ac984787f74adffd70000660000006600000033000"},
    {37, 15, 0, 12, 15, 12, "02bec30000a90000c917d1004e10001f301f300d500001f301f308b000000c917d12e20000002bec30b80000000000005d12bec40000001d50ba16e1000008b00f400f400003e200f400f40000b7000ba17e10006d00002bec40"},
    {38, 12, 1, 12, 11, 12, "006dfd9100004f946b200009e0000000008f1000000002fb00000000aefa0000427f35fa002f4da005f906f1e90006f9d90bd00006fe103fb313aff8003aefd927f7"},
    {39, 4, 1, 12, 2, 5, "7d7d7d7d25"},
    {40, 6, 1, 12, 4, 15, "008b02f309c00e704f307f109e009e008f006f202f500c9005e100c70036"},
    {41, 6, 1, 12, 4, 15, "7c001e5009c003f300f700cb00bc00ad00bc00d901f506e10b903f204500"},
    {42, 8, 0, 12, 8, 8, "00077000240770432aa89aa2004ee40005cbbc60491771950007700000022000"},
    {43, 13, 1, 11, 11, 11, "0000010000000000e5000000000e5000000000e5000001111e611114fffffffffb14444f8444300000e5000000000e5000000000e5000000000e50000"},
    {44, 5, 1, 2, 3, 4, "2d72f76e1a80"},
    {45, 6, 0, 6, 5, 3, "011113ffff14444"},
    {46, 5, 1, 2, 3, 2, "4f54f5"},
    {47, 5, 0, 12, 6, 13, "0001f30006e0000b90001f40005e0000aa0000e50004f10009b0000e60003f20008c0000d70000"},
    {48, 10, 1, 12, 9, 12, "01aeeb2000ce65ce106f4002f80ad0000bd0db00008f1ea00007f1ea00007f1db00008f1ad0000bd06f4002f800cd65ce1001aeeb200"},
    {49, 10, 1, 12, 8, 12, "29cff2004ebbf2000007f2000007f2000007f2000007f2000007f2000007f2000007f2000007f2000559f6530ffffffb"},
    {50, 10, 1, 12, 8, 12, "49ded910bc768ed1200005f6000002f7000005f500001dc00001be20000be30000be30000ae400009f955553cffffff9"},
    {51, 10, 1, 12, 8, 12, "3bdfea305a767df3000002f8000000f800112ae200cffe3000345ce3000001db000000bd000001ebb9668df46cefda30"},
    {52, 10, 0, 12, 10, 12, "00000af90000005ef9000001d6e9000008c0e900003f30e90000c800e90007d100e9001e6111ea103ffffffff4144444fb41000000e900000000e900"},
    {53, 10, 1, 12, 8, 12, "4fffffe04f7555504f3000004f3100004fefea2039547ee1000004f8000000db000000db000004f8b9769fd17cefd910"},
    {54, 10, 1, 12, 9, 12, "004beec4006fb769502f80000008f1000000bc6dfd700dee649f70df5000be0cf10007f29f10007f24f5000ce00be75af60019efc600"},
    {55, 10, 1, 12, 8, 12, "affffffc355557f8000008f200000db000004f600000ae100001ea000006f400000bd000002f8000008f200000db0000"},
    {56, 10, 1, 12, 9, 12, "04beec5003fc55af508f1000db08f0000cb03e9217f4003dffe5002db549f50ad0000bd0db00008f1cd0000be05fb55af8005beec600"},
    {57, 10, 1, 12, 9, 12, "04beea2003fc56dd10be1003f70ea0000dc0ea0000de0cd0001ff16f912bff007effbae0001320da0000006f403966af9002befc6000"},
    {58, 5, 1, 8, 3, 8, "2f82f80000000000002f82f8"},
    {59, 5, 1, 8, 3, 10, "2f82f80000000000002d72f76e1a80"},
    {60, 13, 1, 10, 11, 10, "00000000002000000028db000016cfd82005bfe940003efa50000003efb6100000004aeea5000000016bfe93000000027cb00000000001"},
    {61, 13, 1, 8, 11, 6, "011111111114fffffffffb14444444443011111111114fffffffffb14444444443"},
    {62, 13, 1, 10, 11, 10, "110000000004fa5000000016bfe93000000027cfd72000000028df900000039ef800028dfc61017cfd8200004e94000000010000000000"},
    {63, 9, 1, 12, 7, 12, "4aeeb30da56de120004f500006f40003ea0002eb0000bd10000d900000b8000000000000e900000ea000"},
    {64, 16, 1, 11, 14, 15, "00017beec82000004ec6435ae60004e60000003e601e6000000003f26c001aed6b50a8b600bc44cf506cd302f3002f504de304f0000e505cc503f2001f50b88a00ca11af68d12e302dff9cfa2006e30011010000007e830026d4000003aefffb500000000022000000"},
    {65, 11, 0, 12, 11, 12, "00009f800000001efe00000005fbf4000000be1ea000002f90af100007f304f60000dd000dc0003f81119f2009fffffff800ec44444cd05f6000006f4ae1000001e9"},
    {66, 11, 1, 12, 9, 12, "6ffffda206f6457ed16f20005f46f20004f46f3113cd16fffffd306f5445ce26f20001e96f20000dc6f20001fb6f6456cf56ffffeb40"},
    {67, 11, 0, 12, 11, 12, "0003aefeb50006fc756af403fa00000330ae100000000eb000000001f9000000001f9000000000eb000000000ae1000000003fa0000033006fc756af40003aefeb50"},
    {68, 12, 1, 12, 11, 12, "6fffeda50006f6457bfb006f200006f906f200000bf16f2000006f46f2000005f56f2000005f56f2000007f46f200000bf16f200006f806f6457bfb006fffeda5000"},
    {69, 10, 1, 12, 9, 12, "6ffffffe06f65555506f20000006f20000006f31111106ffffffb06f64444306f20000006f20000006f20000006f65555506fffffff1"},
    {70, 9, 1, 12, 8, 12, "6ffffff46f6555516f2000006f2000006f3111106fffffc06f6444306f2000006f2000006f2000006f2000006f200000"},
    {71, 12, 0, 12, 12, 12, "0003adfec810006fd7569ec003fa000001700ae1000000000eb0000000001f90000111101f90001ffff10eb0000449f10ae1000007f104fa000007f1007fd7558de10003adfec710"},
    {72, 12, 1, 12, 10, 12, "6f200002f76f200002f76f200002f76f200002f76f311112f76ffffffff76f644445f76f200002f76f200002f76f200002f76f200002f76f200002f7"},
    {73, 5, 1, 12, 3, 12, "6f26f26f26f26f26f26f26f26f26f26f26f2"},
    {74, 5, -1, 12, 5, 15, "006f2006f2006f2006f2006f2006f2006f2006f2006f2006f2006f2007f200af048fa0cd910"},
    {75, 11, 1, 12, 10, 12, "6f20003ec16f2003ec106f204ec1006f24eb10006f7fb100006ffd0000006fbf8000006f29f700006f209f70006f200af6006f2000af606f20000bf5"},
    {76, 9, 1, 12, 8, 12, "6f2000006f2000006f2000006f2000006f2000006f2000006f2000006f2000006f2000006f2000006f6555546ffffffc"},
    {77, 14, 1, 12, 12, 12, "6ff200004ff46fe70000aef46f9d0001f9f46f4f3006e5f46f2c900b94f46f26e02f34f46f21f47d04f46f20aad804f46f205ff204f46f200a9004f46f20000004f46f20000004f4"},
    {78, 12, 1, 12, 10, 12, "6fe10002f66ff70002f66fbe1002f66f4f8002f66f29e102f66f22f802f66f208e12f66f201e92f66f2008f4f66f2001ebf66f20007ff66f20001ef6"},
    {79, 13, 0, 12, 12, 12, "0004befd8100007fc658ed2003fa00002ec00af1000007f40eb0000002f81f90000001fa1f90000001fa0eb0000002f80ae1000007f404fa00002ec0007fc658ee200004befd9100"},
    {80, 10, 1, 12, 9, 12, "6fffec6006f645bf806f2000ce06f20009f16f2000bf06f3127fa06fffffa106f54310006f20000006f20000006f20000006f2000000"},
    {81, 13, 0, 12, 12, 14, "0004befd8100007fc658ed2003fa00002ec00af1000008f40eb0000002f81f90000001fa1f90000001fa0eb0000002f80ae1000007f404fa00002ed0007fc657ee300004beffc20000000009f40000000000be30"},
    {82, 11, 1, 12, 10, 12, "6ffffd80006f645af8006f2000ce006f20009f106f2000be006f3116f6006fffff80006f545bf5006f2001de106f20005f706f20000cd06f200004f6"},
    {83, 10, 1, 12, 9, 12, "04beeda406fb657b80cc0000000db0000000af72000002bffd94000037aef70000001cf10000006f32000009f2dc756afa05adfec700"},
    {84, 10, -1, 12, 11, 12, "1fffffffffc05555ec555400000ea000000000ea000000000ea000000000ea000000000ea000000000ea000000000ea000000000ea000000000ea000000000ea0000"},
    {85, 12, 1, 12, 10, 12, "9f000004f59f000004f59f000004f59f000004f59f000004f59f000004f59f000004f59f000004f58f200006f34f70000be00bf956bf60008dfec500"},
    {86, 11, 0, 12, 11, 12, "ae0000001e95f5000006f40ea00000bd009f10002f8003f60007f2000dc000dc00007f203f600002f809f100000bd0ea0000005f8f40000001efe000000009f80000"},
    {87, 16, 0, 12, 16, 12, "5f40001fe00006f32f70005ef2000ae00db0009bd6000ea009e000c79a002f7006f301f36d006f3002f705e02f209e0000da08b00e60db0000ae0c800a92f700006f3f4007d5f300002faf1003fae000000efc0000efb000000af80000bf7000"},
    {88, 11, 0, 12, 11, 12, "0ae10000cd101ea0007f40006f502f900000be1bd1000002edf400000008fa00000001dfd10000009e4f9000004f707f30001dc000cd0008f30003f803f8000008f3"},
    {89, 10, -1, 12, 11, 12, "0be100003f702ea0000dc0006f5008f30000be13f8000002e9cc00000006ff300000000eb000000000ea000000000ea000000000ea000000000ea000000000ea0000"},
    {90, 11, 0, 12, 11, 12, "1fffffffff105555557fc00000000ce200000009f400000006f700000003fb00000001dd10000000bf300000007f600000004f900000002ee555555514fffffffff4"},
    {91, 6, 1, 12, 4, 15, "9ffa9d219c009c009c009c009c009c009c009c009c009c009c009fea1221"},
    {92, 5, 0, 12, 6, 13, "d700008c00003f20000e600009b00004f10000e50000aa00005e00001f40000b900006e00002f3"},
    {93, 6, 1, 12, 4, 15, "7ffd129d009d009d009d009d009d009d009d009d009d009d009d6efd1222"},
    {94, 13, 1, 12, 11, 5, "000028500000002def6000001dd28f50001cc1007f501cb100006e4"},
    {95, 8, -1, -3, 10, 2, "2ffffffff20222222220"},
    {96, 8, 1, 13, 5, 3, "4f40006d10008b0"},
    {97, 10, 0, 9, 9, 9, "03adfd910048546dc00000003f3007cefff508e7324f50e80003f50e70008f50ad216ef501aeeb3f5"},
    {98, 10, 1, 12, 9, 12, "8e00000008e00000008e00000008e3cfd7008ed649f608f5000ae08f00005f28e00004f48f00005f28f5000ae08ed649f608e3cfd700"},
    {99, 9, 0, 9, 8, 9, "003aefd703ec64690bd100000f8000001f7000000f8000000be1000003ed6469003aefd7"},
    {100, 10, 0, 12, 9, 12, "0000000bb0000000bb0000000bb005dfd5bb04fa45deb0bd0003fb0f80000db1f60000cb0f70000db0bb0002fb04f712ceb005dfd6bb"},
    {101, 10, 0, 9, 9, 9, "003aefc4003ec54af30bd1000ca0f800008e1ffffffff0f92222220bc00000003ec64588002aefda4"},
    {102, 6, 0, 12, 6, 12, "006dfe01f93303f3009ffff815f42104f30004f30004f30004f30004f30004f30004f300"},
    {103, 10, 0, 9, 9, 12, "005dfc5bb04fa45deb0bc0003fb0f70000db1f60000bb0f70000db0bc0003fb04fa45dea005dfd5ca0000001e7019535ce100aefea20"},
    {104, 10, 1, 12, 8, 12, "8e0000008e0000008e0000008e3bed608ed749f48f4000da8f0000ab8e0000ac8e0000ac8e0000ac8e0000ac8e0000ac"},
    {105, 4, 1, 12, 2, 12, "7e6c007e7e7e7e7e7e7e7e7e"},
    {106, 4, -1, 12, 4, 15, "007e006c0000007e007e007e007e007e007e007e007e007e008d14da4eb2"},
    {107, 9, 1, 12, 9, 12, "8e00000008e00000008e00000008e0006f708e007f6008e09e50008eae400008feb000008e4ea00008e04ea0008e003ea008e0003ea0"},
    {108, 4, 1, 12, 2, 12, "7e7e7e7e7e7e7e7e7e7e7e7e"},
    {109, 16, 1, 9, 14, 9, "8e3cfd506deb208ed65bf8c55eb08f4001fd1006f18f0000ea0004f38e0000d80003f48e0000d80003f48e0000d80003f48e0000d80003f48e0000d80003f4"},
    {110, 10, 1, 9, 8, 9, "8e4cfd608fc417f48f3000ca8e0000ab8e0000ac8e0000ac8e0000ac8e0000ac8e0000ac"},
    {111, 10, 0, 9, 9, 9, "004cfeb2004fb55de20cd0002f90f80000bd1f70000ae0f80000bc0cd0002f904fb55de2004cfeb20"},
    {112, 10, 1, 9, 9, 12, "8e4cfd7008fd316f608f40009e08f00005f28e00004f48f10005f28f6000ae08ed749f608e3cfd7008e00000008e00000008e0000000"},
    {113, 10, 0, 9, 9, 12, "005dfd5bb04fa45deb0bc0003fb0f70000db1f60000cb0f70000db0bc0003fb04fa46deb005dfd5bb0000000bb0000000bb0000000bb"},
    {114, 7, 1, 10, 6, 10, "0000008e4cf98fd4228f40008f00008e00008e00008e00008e00008e0000"},
    {115, 8, 0, 9, 8, 9, "02aefda10cc535910f6000000cd63000029efd70000038f5000000f82c6449f419deec50"},
    {116, 6, 0, 12, 6, 12, "04700008e00008e0008ffffd19e22208e00008e00008e00008e00007f00005f733009efd"},
    {117, 10, 1, 9, 8, 9, "ac0000baac0000baac0000baac0000baac0000ba9c0000ca7e0001ea2f813bea05dfd5ba"},
    {118, 9, 0, 9, 9, 9, "5f30000bc0e80001f709d0007f104f400cb000d902f50008e18e10002f5d900000cdf4000006fd000"},
    {119, 13, 0, 9, 13, 9, "3f4006f8002f40e700aec006f10ab00e8f10ac007f03f1e40e8003f47c0b83f4000e8b807c6f1000ace403fbb00006ff100ef800002fc000af400"},
    {120, 9, 0, 9, 9, 9, "1dc0004f603f801ea0007f4bd10000bff4000005fc000001ecf70000bd18f3007f400cd13f80002e9"},
    {121, 9, 0, 9, 9, 12, "5f30000bc0d90002f607e1008e101f600e9000ac05f30004f3bc00000cbf6000006fe0000001f80000006f2000024da00000bfb20000"},
    {122, 8, 0, 9, 8, 9, "2ffffffb022226f800002eb00001cd10000ae200008f400005f600002eb222225ffffffb"},
    {123, 10, 2, 12, 7, 16, "0009ef3006f620008e000008d000008d000009c00003e9000ffc100035e800000ac000009d000008d000008e000006f300001cff30000120"},
    {124, 5, 2, 12, 2, 16, "f5f5f5f5f5f5f5f5f5f5f5f5f5f5f5f5"},
    {125, 10, 2, 12, 7, 16, "feb200024e800000bb00000ab00000ab00000ac000007f400000aff3005f730009d00000ab00000ab00000bb00002e9000ffd30002100000"},
    {126, 13, 1, 7, 11, 4, "0000000000106dfea5227a4d646bfffc410000013200"},
    {177, 13, 1, 10, 11, 10, "00000e5000000000e5000001111e611114fffffffffb14444f8444300000e5000000000e5000000000620000155555555544fffffffffb"},
};
// clang-format on
const int kGlyphCount = static_cast<int>(sizeof kGlyphs / sizeof kGlyphs[0]);
}  // namespace

}  // namespace saltation::plot
