// Everything drawn over the grains: the switchable profile overlays (wind, concentration,
// momentum transfer, h0) on the grains' own height axis, the colour bar, the status line and the
// scene's caption.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/snapshot.h"
#include "render/colormap.h"
#include "render/shape_pass.h"
#include "render/text_pass.h"
#include "render/view.h"

namespace saltation::render {

/// Which overlays render.overlays asks for.
struct Overlays {
  bool wind = false, concentration = false, momentum = false, h0 = false;
  /// Parses render.overlays; throws std::runtime_error for an unknown name.
  static Overlays parse(const std::vector<std::string>& names);
};

/// How a profile's value maps to frame x: value 0 at `anchor`, `full_scale` at `length` px from
/// it, towards the frame's inside (direction +1 from the left edge, -1 from the right edge).
/// A logarithmic axis (decades > 0) puts full_scale / 10^decades, and anything less, at `anchor`.
struct ProfileAxis {
  double anchor = 0;  // px
  double direction = 1;
  double full_scale = 0;  // in the profile's unit; 0 when the profile is not drawn
  double length = 0;      // px
  int decades = 0;        // 0: linear
  double x(double value) const {
    double fraction = value / full_scale;
    if (decades > 0)
      fraction = fraction > 0 ? std::max(0.0, 1 + std::log10(fraction) / decades) : 0;
    return anchor + direction * fraction * length;
  }
};

/// The scales of a drawn frame, for tests and for anyone reading values back from the pixels.
struct FrameLayout {
  ProfileAxis wind;           // m/s: u at the top of the frame on the log law -> 40 % of the width
  ProfileAxis concentration;  // solid fraction, logarithmic: 4 decades up to the maximum's
                              // power of ten -> 15 % of the width
  ProfileAxis momentum;       // N/m^3: rounded-up maximum -> 15 % of the width
};

/// Colours of the overlay strokes (tests look for them).
inline constexpr Rgba8 kInk{25, 25, 25, 255};  // text, wind profiles
inline constexpr Rgba8 kConcentrationInk{230, 85, 13, 255};
inline constexpr Rgba8 kMomentumInk{190, 30, 140, 255};
inline constexpr Rgba8 kBedInk{150, 100, 40, 255};  // h0

class OverlayPass {
 public:
  OverlayPass(int width, int height, const Overlays& overlays);
  /// Draws the overlays, colour bar and labels of one frame; returns the profile scales used.
  FrameLayout draw(const Snapshot& snapshot, const View& view, const ColorScale& scale);

 private:
  /// Queues text (as TextPass::add) over a translucent white backing.
  void label(std::string_view text, double x, double baseline, Rgba8 color,
             Align align = Align::kLeft);
  void status_line(const Snapshot& snapshot);
  /// Queues the caption centred near the top, larger than the labels, over its own backing.
  void caption(const std::string& text);
  void color_bar(const ColorScale& scale);
  void axis(const ProfileAxis& axis, double y, Rgba8 color, const std::string& name);
  /// Draws values(profile_y) as a curve; nodes below the last one at or under from_height are
  /// left out.
  void profile(const Snapshot& snapshot, const View& view, const std::vector<float>& values,
               const ProfileAxis& axis, double width, Rgba8 color, double dash = 0,
               double from_height = -std::numeric_limits<double>::infinity());

  int width_, height_;
  Overlays overlays_;
  TextPass text_;
  ShapePass shapes_;
  ShapeBatch batch_;
  // The caption's text and backing go on top of everything else. Made at the first caption, so
  // frames without one draw exactly as they did before captions existed.
  std::unique_ptr<TextPass> caption_text_;
  ShapeBatch caption_batch_;
  double margin_, bar_height_, line_width_;  // px
};

}  // namespace saltation::render
