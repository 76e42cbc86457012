// Antialiased lines and flat rectangles in pixel coordinates: the strokes of every overlay
// (profiles, h0, axes, colour bar). A ShapeBatch collects them on the CPU, ShapePass draws them.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "render/colormap.h"
#include "render/geometry.h"
#include "render/gl_program.h"

namespace saltation::render {

/// Which points a polyline keeps (Ramer-Douglas-Peucker): those further than `tolerance` px
/// from the line through the kept ones around them, and both ends. A profile has a node every
/// quarter grain, mostly a pixel or two apart, and llvmpipe pays about a microsecond per
/// triangle: this keeps the curve and loses the cost.
std::vector<bool> simplified(const std::vector<Point>& points, double tolerance);

class ShapeBatch {
 public:
  /// Strokes for a frame of width x height px. Dashes are laid only over the frame and a margin
  /// of its own size around it, so a curve that runs far out of the frame (a wild value in a
  /// replayed trajectory) costs no more than one across it. Without a size: 32768 px, beyond
  /// any frame there is.
  ShapeBatch() : ShapeBatch(32768, 32768) {}
  ShapeBatch(int width, int height);
  /// A straight stroke of the given width (px), its ends squared off by half the width.
  void line(Point a, Point b, double width, Rgba8 color);
  /// The same, its colour (and opacity) going over linearly from color_a at a to color_b at b.
  void line(Point a, Point b, double width, Rgba8 color_a, Rgba8 color_b);
  /// Consecutive points joined by strokes; dash > 0 draws dash px, skips dash px, and so on.
  void polyline(const std::vector<Point>& points, double width, Rgba8 color, double dash = 0);
  /// A filled axis-aligned rectangle from corner a to corner b.
  void rect(Point a, Point b, Rgba8 color);
  /// A filled triangle (not antialiased: stroke its edges for that).
  void triangle(Point a, Point b, Point c, Rgba8 color);
  void clear() { vertices_.clear(); }

  struct Vertex {
    float x, y;                // px
    float across, half_width;  // px: distance from the centre line, and the stroke's half width
    Rgba8 color;
  };
  const std::vector<Vertex>& vertices() const { return vertices_; }
  /// The batch as bytes, to tell whether it changed since a frame drawn before.
  std::span<const std::byte> bytes() const { return std::as_bytes(std::span(vertices_)); }

 private:
  Box dash_bounds_;  // px: where dashes are laid
  std::vector<Vertex> vertices_;
};

class ShapePass {
 public:
  ShapePass();
  void draw(const ShapeBatch& batch, int width, int height);

 private:
  GlProgram program_;
  GlVertexStream stream_;
  GLint viewport_;
};

}  // namespace saltation::render
