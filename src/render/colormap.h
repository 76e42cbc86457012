// Perceptually uniform colour maps (tables of assets/colormaps/, compiled in) and the scale that
// turns a grain's speed, velocity component or height into a colour.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/scene.h"
#include "core/snapshot.h"
#include "render/ticks.h"

namespace saltation::render {

struct Rgba8 {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  friend bool operator==(const Rgba8&, const Rgba8&) = default;
};

/// A 256-entry colour map.
class Colormap {
 public:
  /// Sequential: dark violet to yellow (van der Walt & Smith), for speed and height.
  static const Colormap& viridis();
  /// Diverging: blue, light grey at the middle, red (Moreland 2009), for vx and vy.
  static const Colormap& coolwarm();

  /// Entry for t in [0, 1] (clamped; NaN gives the first entry): entry floor(256 t), as matplotlib.
  Rgba8 at(double t) const;
  std::string_view name() const { return name_; }

  /// Parses "r,g,b" lines of floats in [0, 1] ('#' lines are comments); exactly 256 entries.
  Colormap(std::string_view name, std::string_view csv);

 private:
  std::string_view name_;
  std::array<Rgba8, 256> table_{};
};

/// The values at the two ends of a colour map.
struct ColorRange {
  double min = 0, max = 1;
  friend bool operator==(const ColorRange&, const ColorRange&) = default;
};

/// Which quantity colours the grains, its label and its range.
class ColorScale {
 public:
  enum class Quantity { kSpeed, kVx, kVy, kHeight };

  /// The quantity named by render.color_by over `range` (a degenerate range is widened by one
  /// unit). Throws std::runtime_error for an unknown color_by.
  ColorScale(const std::string& color_by, ColorRange range);

  /// The range of a whole run, so one colour means one value in every frame of a movie:
  /// render.color_min/max when given (max >= min); else from the physics, in round numbers:
  /// speed 0 .. 4 u* (saltating grains reach about 3-4 u*, a bed at rest is dark), vx -4 u* ..
  /// 4 u*, vy -2 u* .. 2 u*, with u* the largest of the run (snapshot.u_star_max), and height
  /// 0 .. the top wall above h0. Without wind, the first frame's range, rounded up.
  static ColorRange run_range(const RenderSection& render, const Snapshot& first);
  /// The range of one frame's moving grains (0 .. the fastest, symmetric about 0 for vx and vy):
  /// what the live view shows while its range is unlocked.
  static ColorRange frame_range(Quantity quantity, const Snapshot& snapshot);

  /// The coloured quantity of grain i (m/s, or m above h0 for height).
  double value(const Snapshot& snapshot, std::size_t i) const;
  Rgba8 color(double value) const { return map_->at((value - min_) / (max_ - min_)); }

  Quantity quantity() const { return quantity_; }
  const Colormap& map() const { return *map_; }
  double min() const { return min_; }
  double max() const { return max_; }
  ColorRange range() const { return {min_, max_}; }
  /// Quantity and unit, for the colour bar: "speed [m/s]".
  const std::string& label() const { return label_; }
  /// Round values for the colour bar's ticks, at most `count` of them (round_ticks).
  std::vector<double> ticks(int count) const;

  /// The quantity named by render.color_by; throws std::runtime_error for an unknown name.
  static Quantity parse(const std::string& color_by);

 private:
  Quantity quantity_;
  const Colormap* map_;
  double min_ = 0, max_ = 1;
  std::string label_;
};

/// The smallest 1, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times a power of ten at or above v (0 for v <= 0):
/// range ends a reader takes in at a glance.
double round_up(double v);

/// Colour of floor (fixed) grains, whatever the scale.
inline constexpr Rgba8 kFloorGrey{140, 140, 140, 255};

}  // namespace saltation::render
