// The offscreen GL context the passes draw into. OSMesa is the backend today (Debian 12 ships it;
// Mesa 25.1 removed it), so everything else sees only this interface and an EGL-surfaceless
// backend can take its place.
#pragma once

#include <cstdint>
#include <memory>

#include "render/internal.h"

namespace saltation::render {

class GlContext {
 public:
  virtual ~GlContext() = default;
  /// Binds the context to the calling thread, drawing into `target`: width * height * 4 bytes
  /// of RGBA, top row first, owned by the caller. Cheap when nothing changes, so a frame can
  /// land straight in the buffer that goes on to the PNG encoder, with no copy.
  virtual void bind(std::uint8_t* target) = 0;
  /// Waits for all GL work; afterwards the bound target holds the frame.
  virtual void finish() = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
};

/// A core-profile 3.3 context for width x height RGBA frames, bound to `target` on the calling
/// thread; throws std::runtime_error when no context can be made. `raster_threads` is how many
/// threads llvmpipe rasterises on (0: one per core). It is read once per process, at the first
/// context, and LP_NUM_THREADS in the environment overrides it.
std::unique_ptr<GlContext> make_gl_context(int width, int height, std::uint8_t* target,
                                           int raster_threads = 1);

}  // namespace saltation::render
