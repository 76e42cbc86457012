#include "render/view.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace saltation::render {

View::View(const RenderSection& render, const Snapshot& snapshot)
    : width_(render.width), height_(render.height) {
  double window_width = snapshot.width, window_height = snapshot.height;
  if (render.view_width > 0) {
    if (snapshot.d_mean <= 0)
      throw std::runtime_error(
          "render view: render.view_* are in D_mean, but the snapshot's "
          "d_mean is not positive");
    x0_ = render.view_x * snapshot.d_mean;
    y0_ = render.view_y * snapshot.d_mean;
    window_width = render.view_width * snapshot.d_mean;
    window_height = render.view_height > 0 ? render.view_height * snapshot.d_mean
                                           : window_width * height_ / width_;
  } else if (window_height > 0 && window_width * height_ > window_height * width_) {
    // A box wider than the frame's aspect: its full height, and as much of its (periodic) width
    // as fits, rather than a thin strip with the rest of the frame blank.
    window_width = window_height * width_ / height_;
  }
  if (!(window_width > 0) || !(window_height > 0))
    throw std::runtime_error(
        "render view: the snapshot has no domain size (width and height "
        "must be positive)");
  scale_ = std::min(width_ / window_width, height_ / window_height);
  offset_x_ = 0.5 * (width_ - window_width * scale_);
  offset_y_ = 0.5 * (height_ - window_height * scale_);
}

Copies periodic_copies(double lo, double hi, double left, double right, double period) {
  if (!(lo <= hi) || !(left <= right) || !std::isfinite(hi - lo) || !std::isfinite(right - left))
    return {};
  if (!(period > 0) || !std::isfinite(period))
    return hi < left || lo > right ? Copies{} : Copies{0, 0};
  double first = std::ceil((left - hi) / period), last = std::floor((right - lo) / period);
  if (!(first <= last)) return {};
  if (last - first >= kMostCopies) {
    const double middle = std::round((0.5 * (left + right) - 0.5 * (lo + hi)) / period);
    first = std::max(first, middle - kMostCopies / 2);
    last = std::min(last, first + (kMostCopies - 1));
  }
  constexpr double kPlaced = 0x1p53;
  if (!(std::abs(first) < kPlaced && std::abs(last) < kPlaced)) return {};
  return {static_cast<long>(first), static_cast<long>(last)};
}

}  // namespace saltation::render
