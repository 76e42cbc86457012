// Perceptually uniform colour maps (tables of assets/colormaps/, compiled in) and the scale that
// turns a grain's speed, velocity component or height into a colour.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/scene.h"
#include "core/snapshot.h"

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

/// Which quantity colours the grains, its label and its range in one snapshot.
class ColorScale {
 public:
  enum class Quantity { kSpeed, kVx, kVy, kHeight };

  /// render.color_by and render.color_min/max; max < min means automatic: 0 .. the largest
  /// speed (or height above h0) of the mobile grains, or symmetric about 0 for vx and vy.
  /// Throws std::runtime_error for an unknown color_by.
  ColorScale(const RenderSection& render, const Snapshot& snapshot);

  /// The coloured quantity of grain i (m/s, or m above h0 for height).
  double value(const Snapshot& snapshot, std::size_t i) const;
  Rgba8 color(double value) const { return map_->at((value - min_) / (max_ - min_)); }

  Quantity quantity() const { return quantity_; }
  const Colormap& map() const { return *map_; }
  double min() const { return min_; }
  double max() const { return max_; }
  /// Quantity and unit, for the colour bar: "speed [m/s]".
  const std::string& label() const { return label_; }

  /// The quantity named by render.color_by; throws std::runtime_error for an unknown name.
  static Quantity parse(const std::string& color_by);

 private:
  Quantity quantity_;
  const Colormap* map_;
  double min_ = 0, max_ = 1;
  std::string label_;
};

/// Colour of floor (fixed) grains, whatever the scale.
inline constexpr Rgba8 kFloorGrey{140, 140, 140, 255};

}  // namespace saltation::render
