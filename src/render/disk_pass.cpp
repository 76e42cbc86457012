#include "render/disk_pass.h"

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "render/embedded_shaders.h"

namespace saltation::render {
namespace {

/// A channel two thirds of the way to white.
std::uint8_t fade(std::uint8_t c) {
  return static_cast<std::uint8_t>(255 - (255 - c) / 3);
}

}  // namespace

DiskPass::Batch::Batch(std::string_view vertex_shader, std::string_view name, bool is_instanced)
    : program(vertex_shader, shaders::disk_frag, name),
      viewport(program.uniform("viewport")),
      rim(program.uniform("rim")),
      instanced(is_instanced) {
  stream.bind();
  const auto stride = static_cast<GLsizei>(sizeof(Disk));
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Disk, x)));
  glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Disk, radius)));
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                        reinterpret_cast<void*>(offsetof(Disk, color)));
  for (GLuint attribute = 0; attribute < 3; ++attribute) {
    glEnableVertexAttribArray(attribute);
    if (instanced) glVertexAttribDivisor(attribute, 1);  // per grain, not per corner
  }
}

void DiskPass::Batch::draw(const std::vector<Disk>& disks, const View& view, float rim_px) {
  if (disks.empty()) return;
  program.use();
  glUniform2f(viewport, static_cast<float>(view.width()), static_cast<float>(view.height()));
  glUniform1f(rim, rim_px);
  stream.upload(disks.data(), disks.size() * sizeof(Disk));
  const auto count = static_cast<GLsizei>(disks.size());
  if (instanced)
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, count);
  else
    glDrawArrays(GL_POINTS, 0, count);
}

DiskPass::DiskPass()
    : points_(shaders::disk_point_vert, "disk_point", false),
      quads_(shaders::disk_quad_vert, "disk_quad", true) {
  GLfloat range[2] = {1, 1};
  glGetFloatv(GL_POINT_SIZE_RANGE, range);
  max_point_size_ = range[1];
  glEnable(GL_PROGRAM_POINT_SIZE);  // the vertex shader sets each grain's size
}

void DiskPass::draw(const Snapshot& snapshot, const View& view, const ColorScale& scale) {
  points_batch_.clear();
  quads_batch_.clear();
  const double left = view.left(), right = view.right(), box = snapshot.width;
  for (std::size_t i = 0; i < snapshot.x.size(); ++i) {
    const bool floor = i < snapshot.fixed.size() && snapshot.fixed[i];
    const Rgba8 color = floor ? kFloorGrey : scale.color(scale.value(snapshot, i));
    const double r = 0.5 * snapshot.d[i];
    const auto radius = static_cast<float>(r * view.scale());
    const auto y = static_cast<float>(view.py(snapshot.y[i]));
    if (!std::isfinite(y) || !std::isfinite(radius)) continue;  // nowhere in the frame
    const bool fits_point = 2 * (radius + 1) <= max_point_size_;
    // The domain is periodic in x: a grain across the boundary shows on both sides, and a view
    // wider than the box shows it again in each copy, faded so the copies read as copies.
    const double x = snapshot.x[i];
    const Copies copies = periodic_copies(x - r, x + r, left, right, box);
    for (long k = copies.first; k <= copies.last; ++k) {
      const double xk = x + static_cast<double>(k) * box;
      if (xk + r < left || xk - r > right) continue;
      const bool copy = box > 0 && (xk + r <= 0 || xk - r >= box);
      const Rgba8 c = copy ? Rgba8{fade(color.r), fade(color.g), fade(color.b), color.a} : color;
      const double px = view.px(xk), reach = radius + 1.0;
      // GL clips a point by its centre, so one reaching in from outside the frame would vanish.
      const bool inside = px - reach >= 0 && px + reach <= view.width() && y - reach >= 0 &&
                          y + reach <= view.height();
      (fits_point && inside ? points_batch_ : quads_batch_)
          .push_back({static_cast<float>(px), y, radius, c});
    }
  }
  // A diverging map is pale at its middle: a dark rim keeps resting grains visible on white.
  const float rim = &scale.map() == &Colormap::coolwarm() ? 1.5f : 0.0f;
  points_.draw(points_batch_, view, rim);
  quads_.draw(quads_batch_, view, rim);
}

}  // namespace saltation::render
