#include "render/renderer.h"

#include <stdexcept>
#include <string>

#include "render/disk_pass.h"
#include "render/gl.h"
#include "render/gl_context.h"
#include "render/trail_pass.h"
#include "render/view.h"

namespace saltation::render {

Renderer::Renderer(const RenderSection& render) : render_(render) {
  ColorScale::parse(render.color_by);  // fail now, not at the first frame
  const Overlays overlays = Overlays::parse(render.overlays);
  pixels_.resize(static_cast<std::size_t>(render.width) * render.height * 4);
  context_ = make_gl_context(render.width, render.height, pixels_.data());
  disks_ = std::make_unique<DiskPass>();
  if (render.trails > 0) trails_ = std::make_unique<TrailPass>(render.trails);
  overlays_ = std::make_unique<OverlayPass>(render.width, render.height, overlays);
}

Renderer::~Renderer() {
  // The passes free GL objects: their context must be current while they go.
  if (context_) context_->bind(pixels_.data());
  overlays_.reset();
  trails_.reset();
  disks_.reset();
}

const std::vector<std::uint8_t>& Renderer::draw(const Snapshot& snapshot) {
  draw_into(snapshot, pixels_.data());
  return pixels_;
}

void Renderer::draw_into(const Snapshot& snapshot, std::uint8_t* rgba) {
  context_->bind(rgba);
  const View view(render_, snapshot);
  const ColorScale scale(render_, snapshot);

  glViewport(0, 0, render_.width, render_.height);
  glClearColor(kBackground.r / 255.0f, kBackground.g / 255.0f, kBackground.b / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  glEnable(GL_BLEND);
  // Colour blends by coverage; alpha accumulates so the frame stays opaque.
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

  if (trails_) trails_->draw(snapshot, view, scale);
  disks_->draw(snapshot, view, scale);
  layout_ = overlays_->draw(snapshot, view, scale);

  context_->finish();
  if (const GLenum error = glGetError(); error != GL_NO_ERROR)
    throw std::runtime_error("renderer: GL error " + std::to_string(error) + " drawing frame " +
                             std::to_string(snapshot.frame));
}

}  // namespace saltation::render
