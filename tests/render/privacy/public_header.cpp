// Must build, as app code does: the public headers need none of the renderer's internals.
#include "render/canvas.h"
#include "render/frame_sink.h"
#include "render/renderer.h"

int privacy_check() {
  return static_cast<int>(saltation::render::Marker::kCircle);
}
