// A picture for figures, in pixel coordinates (y down): strokes, markers, filled rectangles and
// text, drawn in the order they are given with the renderer's passes (antialiased strokes,
// FreeType text in DejaVu Sans with the symbols labels use) into an offscreen GL context of its
// own, and written as PNG. The figures' plotter draws on it; it hides every GL detail.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "render/colormap.h"
#include "render/geometry.h"

namespace saltation::render {

enum class Marker { kCircle, kRing, kSquare, kTriangle, kTriangleDown, kDiamond, kStar, kHexagon };

/// Vertical extent of a text size: pixels from the baseline up to the top of the tallest glyph
/// and down to the lowest descender, and the line spacing.
struct TextMetrics {
  int ascent = 0, descent = 0, line_height = 0;
};

class Canvas {
 public:
  /// A width x height canvas filled with `background`; throws std::runtime_error when no GL
  /// context can be made.
  explicit Canvas(int width, int height, Rgba8 background = {255, 255, 255, 255});
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

  /// A straight stroke `width` px wide, its ends squared off by half the width.
  void line(Point a, Point b, double width, Rgba8 color);
  /// Consecutive points joined by strokes; dash > 0 draws dash px, skips dash px, and so on.
  void polyline(const std::vector<Point>& points, double width, Rgba8 color, double dash = 0);
  /// A filled axis-aligned rectangle from corner a to corner b.
  void rect(Point a, Point b, Rgba8 color);
  /// A marker `size` px across centred at `at`, filled with `color` and outlined in it; hollow:
  /// white inside, so it reads as hollow over lines. A ring is never filled.
  void marker(Marker shape, Point at, double size, Rgba8 color, bool hollow = false);

  /// UTF-8 text of `size` px (the em height), its baseline at at.y and its left end, centre or
  /// right end at at.x, snapped to whole pixels.
  void text(std::string_view utf8, Point at, int size, Rgba8 color, Align align = Align::kLeft);
  /// Width of the text in px.
  double measure(std::string_view utf8, int size);
  TextMetrics metrics(int size);
  /// The box text(utf8, at, size, align) covers: its advance across, ascent and descent down.
  Box text_box(std::string_view utf8, Point at, int size, Align align = Align::kLeft);

  /// The picture so far: RGBA, top row first, valid until the next drawing call.
  const std::vector<std::uint8_t>& pixels();
  /// Writes the picture as PNG (render::write_png); throws std::runtime_error on failure.
  void write_png(const std::string& path);

 private:
  class Passes;
  int width_, height_;
  std::vector<std::uint8_t> pixels_;
  std::unique_ptr<Passes> passes_;
};

}  // namespace saltation::render
