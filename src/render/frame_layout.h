// Where a drawn frame put its overlays and labels (Renderer::layout): the profile axes, the end
// of the header band, the colour bar and every label's box.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/geometry.h"

namespace saltation::render {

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

/// Where a drawn frame put things, for tests and for anyone reading values back from the pixels.
/// Text lives in a header band at the top; curves are drawn only below it (plot_top), so no
/// curve crosses a label.
struct FrameLayout {
  ProfileAxis wind;           // m/s: the log law's u at the view's top for the run's largest u*,
                              // rounded up -> 40 % of the width; fixed for the run
  ProfileAxis concentration;  // solid fraction, logarithmic: 10^-4 .. 1 -> 15 % of the width
  ProfileAxis momentum;       // N/m^3: the averaged profile's largest, rounded up -> 15 % of
                              // the width
  double plot_top = 0;        // px: the header band ends here
  Box color_bar;              // the bar's coloured pixels
  std::vector<Box> text;      // every label's glyphs
};

}  // namespace saltation::render
