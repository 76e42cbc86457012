// Grains as antialiased disks (signed-distance fragment shader) at their true diameters: one
// point sprite per grain, or an instanced quad for a grain too big for a point sprite or cut by
// the frame's edge.
#pragma once

#include <vector>

#include "core/snapshot.h"
#include "render/colormap.h"
#include "render/gl_program.h"
#include "render/view.h"

namespace saltation::render {

class DiskPass {
 public:
  DiskPass();
  /// Draws every grain of the snapshot; floor grains grey, the others coloured by `scale`.
  void draw(const Snapshot& snapshot, const View& view, const ColorScale& scale);

 private:
  struct Disk {
    float x, y, radius;  // px
    Rgba8 color;
  };
  /// One way of drawing disks: a program and its vertex stream.
  struct Batch {
    Batch(std::string_view vertex_shader, std::string_view name, bool instanced);
    void draw(const std::vector<Disk>& disks, const View& view, float rim_px);
    GlProgram program;
    GlVertexStream stream;
    GLint viewport, rim;
    bool instanced;
  };
  Batch points_, quads_;
  float max_point_size_;                          // px, the implementation's largest point sprite
  std::vector<Disk> points_batch_, quads_batch_;  // this frame's disks, by way of drawing
};

}  // namespace saltation::render
