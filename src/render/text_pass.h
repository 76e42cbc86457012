// Labels: FreeType rasterises the embedded DejaVu Sans once into a glyph atlas; each string is a
// row of textured quads, snapped to whole pixels so the text is crisp and identical every frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "render/colormap.h"
#include "render/geometry.h"
#include "render/gl_program.h"

namespace saltation::render {

class TextPass {
 public:
  /// Glyphs of pixel_size px (the em height) for ASCII, Latin-1 and the few symbols the labels use.
  explicit TextPass(int pixel_size);
  ~TextPass();
  TextPass(const TextPass&) = delete;
  TextPass& operator=(const TextPass&) = delete;

  /// Queues UTF-8 text with its baseline at y and its left end, centre or right end at x (px).
  void add(std::string_view utf8, double x, double y, Rgba8 color, Align align = Align::kLeft);
  /// Width of the text in px.
  double measure(std::string_view utf8) const;
  /// Pixels from the baseline up to the top of the tallest glyph, and the line spacing.
  int ascent() const { return ascent_; }
  /// Pixels from the baseline down to the lowest descender.
  int descent() const { return descent_; }
  int line_height() const { return line_height_; }

  /// The queued text as bytes, to tell whether it changed since a frame drawn before.
  std::span<const std::byte> queued() const { return std::as_bytes(std::span(vertices_)); }
  /// Empties the queue without drawing.
  void clear() { vertices_.clear(); }
  /// Draws the queued text and empties the queue.
  void draw(int width, int height);

 private:
  struct Glyph {
    float u0, v0, u1, v1;  // atlas coordinates, normalised
    int width, height;     // px
    int left, top;         // px from the pen to the bitmap's left edge and up to its top
    int advance;           // px
  };
  struct Vertex {
    float x, y, u, v;
    Rgba8 color;
  };
  const Glyph& glyph(char32_t code) const;

  std::unordered_map<char32_t, Glyph> glyphs_;
  int ascent_ = 0, descent_ = 0, line_height_ = 0;
  GlProgram program_;
  GlVertexStream stream_;
  GLint viewport_;
  GLuint atlas_ = 0;
  std::vector<Vertex> vertices_;
};

}  // namespace saltation::render
