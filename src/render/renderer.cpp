#include "render/renderer.h"

#include <stdexcept>
#include <string>

#include "render/disk_pass.h"
#include "render/gl.h"
#include "render/gl_context.h"
#include "render/overlay_pass.h"
#include "render/trail_pass.h"
#include "render/view.h"

namespace saltation::render {

Renderer::Renderer(const RenderSection& render, int raster_threads) : render_(render) {
  ColorScale::parse(render.color_by);  // fail now, not at the first frame
  Overlays::parse(render.overlays);
  pixels_.resize(static_cast<std::size_t>(render.width) * render.height * 4);
  context_ = make_gl_context(render.width, render.height, pixels_.data(), raster_threads);
  disks_ = std::make_unique<DiskPass>();
  if (render.trails > 0) trails_ = std::make_unique<TrailPass>(render.trails);
  overlays_ = std::make_unique<OverlayPass>(render);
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
  // One range for the whole run, so a colour means one value in every frame.
  if (!range_ || !range_locked_)
    range_ = range_locked_ ? ColorScale::run_range(render_, snapshot)
                           : ColorScale::frame_range(ColorScale::parse(render_.color_by), snapshot);
  const ColorScale scale(render_.color_by, *range_);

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

void Renderer::lock_color_range(bool locked) {
  // Locked again, the last frame's range holds, rounded out to round numbers.
  if (locked && !range_locked_ && range_)
    range_ = ColorRange{range_->min < 0 ? -round_up(-range_->min) : 0.0, round_up(range_->max)};
  range_locked_ = locked;
}

}  // namespace saltation::render
