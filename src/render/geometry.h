// Pixel geometry shared by the passes and the canvas: points and boxes in frame pixels (y down),
// and how text is anchored.
#pragma once

namespace saltation::render {

struct Point {
  double x = 0, y = 0;  // px, y down
};

/// An axis-aligned box in frame pixels (y down).
struct Box {
  double left = 0, top = 0, right = 0, bottom = 0;
  bool overlaps(const Box& o) const {
    return left < o.right && o.left < right && top < o.bottom && o.top < bottom;
  }
  bool contains(double x, double y) const {
    return x >= left && x < right && y >= top && y < bottom;
  }
};

/// Which end of a line of text sits at its anchor.
enum class Align { kLeft, kCenter, kRight };

}  // namespace saltation::render
