// Fading trails behind the moving grains (render.trails): each frame keeps the grains' positions
// of the last `trails` seconds of frames and strokes a polyline through them under the disks,
// transparent at the oldest end, so a hop reads as a path rather than as a jump between frames.
// The resting bed draws nothing: a grain whose trail is shorter than its own diameter is skipped. A
// trail ends a domain width behind its grain at most, so a fast grain's does not lie over itself.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "core/snapshot.h"
#include "render/colormap.h"
#include "render/shape_pass.h"
#include "render/view.h"

namespace saltation::render {

class TrailPass {
 public:
  /// Trails covering `seconds` (> 0) of simulated time.
  explicit TrailPass(double seconds);

  /// Adds the snapshot to the history and draws every mobile grain's trail, in the grain's
  /// colour on `scale`. Call once per frame, in time order, before the disks. The history starts
  /// over when the grain count changes, time goes backwards or the snapshot comes more than
  /// `seconds` after the last one (a re-render, a seek), so no stroke joins unrelated positions;
  /// a snapshot at the time of the last one (a redraw) replaces it.
  void draw(const Snapshot& snapshot, const View& view, const ColorScale& scale);

  /// Most segments per trail, whatever the frame rate: the cost per grain stays bounded.
  static constexpr std::size_t kMaxSegments = 32;
  /// Opacity of the newest end of a trail; the oldest end is transparent.
  static constexpr double kMaxAlpha = 0.6;
  /// Stroke width as a fraction of the grain's diameter.
  static constexpr double kWidth = 0.6;

 private:
  struct Frame {
    double t = 0;                    // s
    std::vector<float> x, y;         // m, as in the snapshot (x wrapped into [0, width))
    std::vector<std::int32_t> laps;  // times each grain crossed x = width rightwards, net
  };
  /// The current frame's history, with frames older than needed dropped.
  void remember(const Snapshot& snapshot);
  /// Queues grain i's trail, when it is as long as the grain is wide, with every periodic copy
  /// that reaches into the frame.
  void stroke(const Snapshot& snapshot, std::size_t i, const View& view, const ColorScale& scale);

  double seconds_;
  std::deque<Frame> history_;  // oldest first; the front may be older than seconds_
  std::vector<Frame> spare_;   // dropped frames, their vectors reused
  std::vector<Point> points_;  // scratch: one trail's joints (px), newest first
  std::vector<double> ages_;   // and their ages (s)
  ShapeBatch batch_;
  ShapePass shapes_;
};

}  // namespace saltation::render
