// One frame from one snapshot: grains as disks, then overlays and labels, into an offscreen GL
// context. Usable on its own (tests, benchmarks); FrameSink runs one on its render thread.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/scene.h"
#include "core/snapshot.h"
#include "render/colormap.h"
#include "render/frame_layout.h"

namespace saltation::render {

class GlContext;
class DiskPass;
class OverlayPass;
class TrailPass;

class Renderer {
 public:
  /// Makes the GL context (render.width x render.height) and the passes on the calling thread;
  /// throws std::runtime_error when there is no GL context or the section names an unknown
  /// colour quantity or overlay. llvmpipe rasterises on `raster_threads` (make_gl_context).
  explicit Renderer(const RenderSection& render, int raster_threads = 1);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws the snapshot; returns RGBA pixels, top row first, valid until the next draw.
  const std::vector<std::uint8_t>& draw(const Snapshot& snapshot);
  /// Draws the snapshot into `rgba` (width * height * 4 bytes, the caller's).
  void draw_into(const Snapshot& snapshot, std::uint8_t* rgba);

  int width() const { return render_.width; }
  int height() const { return render_.height; }
  /// Where the last frame put its overlays and labels.
  const FrameLayout& layout() const { return layout_; }

  /// The colour range in force; fixed at the first frame (ColorScale::run_range) while locked.
  std::optional<ColorRange> color_range() const { return range_; }
  /// Locked (the default), every frame shares one range; unlocked, each frame takes its own
  /// (ColorScale::frame_range), as the live view offers. Locking again keeps the last frame's
  /// range, rounded out.
  void lock_color_range(bool locked);
  bool color_range_locked() const { return range_locked_; }

 private:
  RenderSection render_;
  std::vector<std::uint8_t> pixels_;  // the frame of draw()
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<DiskPass> disks_;
  std::unique_ptr<TrailPass> trails_;  // only when render.trails > 0
  std::unique_ptr<OverlayPass> overlays_;
  FrameLayout layout_;
  std::optional<ColorRange> range_;
  bool range_locked_ = true;
};

/// Background of every frame.
inline constexpr Rgba8 kBackground{255, 255, 255, 255};

}  // namespace saltation::render
