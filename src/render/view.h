// The camera: which part of the world a frame shows, and where a world point lands in it.
#pragma once

#include "core/scene.h"
#include "core/snapshot.h"

namespace saltation::render {

/// Maps world coordinates (m; x right, y up) to frame pixels (x right, y down; pixel (i, j)
/// covers [i, i+1) x [j, j+1), so its centre is at (i + 0.5, j + 0.5)). One scale for both axes,
/// so grains stay round; a window of another aspect than the frame is centred in it.
class View {
 public:
  /// The render.view_* window (in D_mean) of this snapshot; view_height <= 0 takes the frame's
  /// aspect ratio. With view_width <= 0, the whole domain, or for a domain wider than the
  /// frame's aspect (250 x 75 D in 16:9) its full height from x = 0 and the width that fits.
  View(const RenderSection& render, const Snapshot& snapshot);

  double px(double x) const { return offset_x_ + (x - x0_) * scale_; }
  double py(double y) const { return height_ - (offset_y_ + (y - y0_) * scale_); }
  /// Pixels per metre.
  double scale() const { return scale_; }
  /// World height (m) at the top edge of the frame.
  double top() const { return y0_ + (height_ - offset_y_) / scale_; }
  /// World x (m) at the left and right edges of the frame.
  double left() const { return x0_ - offset_x_ / scale_; }
  double right() const { return x0_ + (width_ - offset_x_) / scale_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  double x0_ = 0, y0_ = 0;              // m, bottom-left corner of the window
  double scale_ = 1;                    // px per m
  double offset_x_ = 0, offset_y_ = 0;  // px of frame left of and below the window
};

/// The copies k of the span [lo, hi] shifted by k * period (the periodic domain) that reach into
/// [left, right]: k from first to last (none when first > last). At most kMostCopies, those
/// nearest the middle of [left, right]: a view thousands of periods wide, or a grain that wide (a
/// wild value in a replayed trajectory), would cost a stroke per period, and copies beyond 2^53
/// periods have no place a double can tell. Without a period (<= 0): copy 0 alone, if it reaches.
struct Copies {
  long first = 0, last = -1;
};
inline constexpr long kMostCopies = 64;
Copies periodic_copies(double lo, double hi, double left, double right, double period);

}  // namespace saltation::render
