// A band of the frame whose content rarely changes (the overlay's header: its backing, labels,
// axes and colour bar), drawn once into a texture and composited over each frame until what it
// is drawn from changes. llvmpipe pays microseconds per triangle and the header is over a
// thousand of them; one textured quad costs a fraction of that.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <span>
#include <vector>

#include "render/gl_program.h"

namespace saltation::render {

class LayerCache {
 public:
  /// A transparent layer of the frame's size (px).
  LayerCache(int width, int height);
  ~LayerCache();
  LayerCache(const LayerCache&) = delete;
  LayerCache& operator=(const LayerCache&) = delete;

  /// Whether the layer must be drawn again: `parts`, every byte it is drawn from (vertex lists,
  /// in drawing order), differ from what the cached layer was drawn from. They are remembered.
  bool stale(std::initializer_list<std::span<const std::byte>> parts);

  /// Until end(), drawing goes into the layer's rows [0, rows) (y down), cleared to transparent.
  /// Blending as the frame's (source alpha over) leaves premultiplied colour in the layer.
  void begin(int rows);
  void end();

  /// Composites the layer's rows [0, rows) over the frame (premultiplied alpha over).
  void draw(int rows);

 private:
  int width_, height_;
  std::vector<std::byte> key_;
  bool drawn_ = false;  // the layer holds something: key_ describes it
  GLuint texture_ = 0, framebuffer_ = 0, empty_vao_ = 0;
  GlProgram program_;
  GLint viewport_, rows_;
};

}  // namespace saltation::render
