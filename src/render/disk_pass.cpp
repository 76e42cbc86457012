#include "render/disk_pass.h"

#include <cstddef>

#include "render/embedded_shaders.h"

namespace saltation::render {

DiskPass::Batch::Batch(std::string_view vertex_shader, std::string_view name, bool is_instanced)
    : program(vertex_shader, shaders::disk_frag, name),
      viewport(program.uniform("viewport")),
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

void DiskPass::Batch::draw(const std::vector<Disk>& disks, const View& view) {
  if (disks.empty()) return;
  program.use();
  glUniform2f(viewport, static_cast<float>(view.width()), static_cast<float>(view.height()));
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
  const double left = view.left(), right = view.right();
  for (std::size_t i = 0; i < snapshot.x.size(); ++i) {
    const bool floor = i < snapshot.fixed.size() && snapshot.fixed[i];
    const Rgba8 color = floor ? kFloorGrey : scale.color(scale.value(snapshot, i));
    const double r = 0.5 * snapshot.d[i];
    const auto radius = static_cast<float>(r * view.scale());
    const auto y = static_cast<float>(view.py(snapshot.y[i]));
    const bool fits_point = 2 * (radius + 1) <= max_point_size_;
    // The domain is periodic in x: a grain across the boundary shows on both sides.
    for (const double shift : {0.0, -snapshot.width, snapshot.width}) {
      const double x = snapshot.x[i] + shift;
      if (shift != 0 && (snapshot.width <= 0 || x + r < left || x - r > right)) continue;
      const double px = view.px(x), py = view.py(snapshot.y[i]), reach = radius + 1.0;
      // GL clips a point by its centre, so one reaching in from outside the frame would vanish.
      const bool inside = px - reach >= 0 && px + reach <= view.width() && py - reach >= 0 &&
                          py + reach <= view.height();
      (fits_point && inside ? points_batch_ : quads_batch_)
          .push_back({static_cast<float>(px), y, radius, color});
    }
  }
  points_.draw(points_batch_, view);
  quads_.draw(quads_batch_, view);
}

}  // namespace saltation::render
