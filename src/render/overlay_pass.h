// Everything drawn over the grains: the switchable profile curves (wind, concentration, momentum
// transfer, h0) on the grains' own height axis, clipped below a header band that holds all the
// text (title, status line, axes, a legend naming each curve, scale bar, colour bar, caption),
// laid out in rows and columns so that no text overlaps text and no curve crosses a label.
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
#include "render/frame_layout.h"
#include "render/layer_cache.h"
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

/// A profile averaged over the last `tau` seconds of frames (an exponential moving average), so
/// the instantaneous, spiky concentration and momentum profiles read as the profiles they are
/// averages of. It starts over when the node count changes, time goes backwards or a gap is
/// longer than ten averaging times (a replay, a seek).
class ProfileAverage {
 public:
  explicit ProfileAverage(double tau) : tau_(tau) {}
  /// Takes the profile at time t (s); NaN nodes hold their average.
  void add(double t, const std::vector<float>& values);
  const std::vector<float>& values() const { return average_; }

 private:
  double tau_, last_t_ = 0;
  std::vector<float> average_;
};

/// Colours of the overlay strokes (tests look for them). Text is always kInk, so a saturated
/// pixel in a text box could only be a curve.
/// s over which the concentration and momentum curves are averaged.
inline constexpr double kProfileAverage = 0.05;

inline constexpr Rgba8 kInk{25, 25, 25, 255};  // text
inline constexpr Rgba8 kWindInk{20, 90, 170, 255};
inline constexpr Rgba8 kConcentrationInk{230, 85, 13, 255};
inline constexpr Rgba8 kMomentumInk{190, 30, 140, 255};
inline constexpr Rgba8 kBedInk{150, 100, 40, 255};  // h0

class OverlayPass {
 public:
  /// The overlays of render.overlays (throws std::runtime_error for an unknown one), the header
  /// (render.title, the time rounded to the frame interval, the slow-motion factor) and the
  /// colour bar, sized for render.width x render.height.
  explicit OverlayPass(const RenderSection& render);
  /// Draws the overlays, colour bar and labels of one frame; returns where they went.
  FrameLayout draw(const Snapshot& snapshot, const View& view, const ColorScale& scale);

 private:
  /// The pitch of the header's rows: a label's box and a pixel between them.
  double row_height() const {
    return std::max<double>(text_.line_height(), text_.ascent() + text_.descent() + 1);
  }
  /// From the row above to an axis line: room for its ticks and for its name beside it.
  double axis_drop() const { return std::max(0.5 * bar_height_, 0.65 * text_.ascent() + 1); }
  /// A label placed: its text, anchor (as TextPass::add) and glyphs' box.
  struct Label {
    std::string text;
    double x = 0, baseline = 0;
    Align align = Align::kLeft;
    Box box;
  };
  Label place_label(std::string text, double x, double baseline, Align align) const;
  /// Queues the label's text, and its translucent white backing into `halos`.
  void queue_label(const Label& label, ShapeBatch& halos);
  /// Queues text (as TextPass::add) over a translucent white backing; records its box.
  void label(std::string_view text, double x, double baseline, Align align = Align::kLeft);
  /// The header's left column from (x, y): title, status line, wind axis, legend; returns its
  /// bottom.
  double left_column(const Snapshot& snapshot, const View& view, double y, double room,
                     bool with_legend);
  /// The right column, right-aligned at the frame's margin from y: colour bar, then the axes of
  /// the right-hand profiles; returns its bottom.
  double right_column(const ColorScale& scale, double y);
  double right_column_width() const;
  double left_column_min_width(const Snapshot& snapshot) const;
  std::string status(const Snapshot& snapshot) const;
  void color_bar(const ColorScale& scale, double y);
  /// An axis line at y with round ticks and their values below; returns the bottom of its labels.
  double axis(const ProfileAxis& axis, double y, Rgba8 color, const std::string& name);
  /// The legend's entries (a stroke sample and its name) in rows from (x, y) within `room` px.
  double legend(const Snapshot& snapshot, const View& view, double x, double y, double room);
  /// Queues the caption centred at y, larger than the labels; returns its bottom.
  double caption(const std::string& text, double y);
  /// Draws values(profile_y) as a curve; nodes below the last one at or under from_height are
  /// left out.
  void profile(const Snapshot& snapshot, const View& view, const std::vector<float>& values,
               const ProfileAxis& axis, double width, Rgba8 color, double dash = 0,
               double from_height = -std::numeric_limits<double>::infinity());
  /// The profile scales of this frame: the wind axis fixed at the first frame with profiles for
  /// the whole run; the running means taken in, and the momentum axis following them.
  void fix_scales(const Snapshot& snapshot, const View& view);

  int width_, height_;
  Overlays overlays_;
  std::string title_;
  int time_decimals_;
  double slow_motion_;
  TextPass text_;
  ShapePass shapes_;
  ShapeBatch band_, curves_, batch_;  // drawn in this order
  LayerCache header_;                 // band_, batch_ and the text but the status line
  Label status_;                      // this frame's status line
  // The caption's own, larger text. Made at the first caption.
  std::unique_ptr<TextPass> caption_text_;
  double margin_, bar_height_, line_width_;  // px
  FrameLayout layout_;
  bool scales_fixed_ = false;
  double wind_full_ = 0;  // m/s, fixed at the first frame with profiles
  ProfileAverage concentration_{kProfileAverage}, momentum_{kProfileAverage};
};

}  // namespace saltation::render
