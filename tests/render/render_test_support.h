// Helpers shared by the render tests: scratch folders, pixel access, the small reference scene.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/scene.h"
#include "render/colormap.h"
#include "synthetic_snapshot.h"

namespace saltation::render::testing {

/// A fresh empty folder under the system temp dir, removed when the object goes.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("saltation_render_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

/// The pixel at column x, row y (top row 0) of an RGBA image.
inline Rgba8 pixel(const std::vector<std::uint8_t>& rgba, int width, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 4;
  return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

/// Largest channel difference between two colours (alpha ignored).
inline int difference(Rgba8 a, Rgba8 b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

/// A small render section: 480 x 144 px, whole domain, no overlays unless asked.
inline RenderSection small_section(std::vector<std::string> overlays = {}) {
  RenderSection render;
  render.enabled = true;
  render.width = 480;
  render.height = 144;
  render.overlays = std::move(overlays);
  return render;
}

/// The reference scene: a 40 x 12 D domain (12 px per grain at 480 x 144), floor, one bed row and
/// a few grains in flight, with all profiles.
inline Snapshot small_scene(int frame = 0) {
  Snapshot s = saltation_snapshot(48, 40, 12, 7);
  s.frame = frame;
  s.t = 0.5 + 0.01 * frame;
  s.q_tilde = 0.8 + 0.1 * frame;
  // The flying grains drift with the frame, so consecutive frames differ.
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (!s.fixed[i] && s.y[i] > s.h0)
      s.x[i] = static_cast<float>(std::fmod(s.x[i] + frame * 0.3 * s.d_mean, s.width));
  return s;
}

}  // namespace saltation::render::testing
