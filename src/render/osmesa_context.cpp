// GlContext on OSMesa (Mesa 22.3, llvmpipe). Measured on this machine: a core 3.3 or 4.5 context
// works (4.6 fails), RGB buffers render corrupted so the buffer is RGBA, and the buffer is filled
// at glFinish.
#include <GL/osmesa.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

#include "render/gl_context.h"

namespace saltation::render {
namespace {

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext(int width, int height, std::uint8_t* target, int raster_threads)
      : width_(width), height_(height) {
    if (width <= 0 || height <= 0)
      throw std::runtime_error("GL context: bad frame size " + std::to_string(width) + "x" +
                               std::to_string(height));
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    // llvmpipe rasterizes on as many threads as there are cores. Beside a simulation one keeps
    // its core free; a replay has every core. The user's LP_NUM_THREADS wins.
    const int threads = raster_threads > 0
                            ? raster_threads
                            : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), /*overwrite=*/0);
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!context_)
      throw std::runtime_error(
          "GL context: OSMesaCreateContextAttribs failed (no OSMesa core 3.3 "
          "context; is libosmesa6 with llvmpipe installed?)");
    bind(target);
  }

  ~OsMesaContext() override {
    if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context_);
  }

  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  void bind(std::uint8_t* target) override {
    if (OSMesaGetCurrentContext() == context_ && target == target_) return;
    if (!OSMesaMakeCurrent(context_, target, GL_UNSIGNED_BYTE, width_, height_))
      throw std::runtime_error("GL context: OSMesaMakeCurrent failed for " +
                               std::to_string(width_) + "x" + std::to_string(height_));
    target_ = target;
    // Top row first, like PNG and ffmpeg's rawvideo: no flip anywhere downstream.
    OSMesaPixelStore(OSMESA_Y_UP, 0);
  }

  void finish() override { glFinish(); }
  int width() const override { return width_; }
  int height() const override { return height_; }

 private:
  int width_, height_;
  OSMesaContext context_ = nullptr;
  std::uint8_t* target_ = nullptr;  // where frames land (the caller's memory)
};

}  // namespace

std::unique_ptr<GlContext> make_gl_context(int width, int height, std::uint8_t* target,
                                           int raster_threads) {
  return std::make_unique<OsMesaContext>(width, height, target, raster_threads);
}

}  // namespace saltation::render
