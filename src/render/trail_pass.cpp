#include "render/trail_pass.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace saltation::render {

namespace {

// A frame this much later than the trail length still continues the history: frame times are
// sums of 1/fps and trails = 1/fps must not start over at every frame by rounding.
constexpr double kGapSlack = 1e-9;

}  // namespace

TrailPass::TrailPass(double seconds) : seconds_(seconds) {}

void TrailPass::remember(const Snapshot& snapshot) {
  const std::size_t n = snapshot.x.size();
  if (!history_.empty()) {
    const Frame& last = history_.back();
    if (last.x.size() != n || snapshot.t < last.t ||
        snapshot.t - last.t > seconds_ * (1 + kGapSlack)) {
      for (Frame& frame : history_) spare_.push_back(std::move(frame));
      history_.clear();
    } else if (snapshot.t == last.t) {  // the same frame drawn again: it replaces itself
      spare_.push_back(std::move(history_.back()));
      history_.pop_back();
    }
  }

  Frame frame;
  if (!spare_.empty()) {
    frame = std::move(spare_.back());
    spare_.pop_back();
  }
  frame.t = snapshot.t;
  frame.x.assign(snapshot.x.begin(), snapshot.x.end());
  frame.y.assign(snapshot.y.begin(), snapshot.y.end());
  frame.laps.assign(n, 0);
  // Count the laps of the periodic domain, so x + laps * width runs on across the boundary: a
  // step of more than half the width between frames is a wrap.
  if (!history_.empty() && snapshot.width > 0) {
    const Frame& last = history_.back();
    const double half = 0.5 * snapshot.width;
    for (std::size_t i = 0; i < n; ++i) {
      const double step = double{frame.x[i]} - last.x[i];
      frame.laps[i] = last.laps[i] + (step < -half ? 1 : step > half ? -1 : 0);
    }
  }
  history_.push_back(std::move(frame));

  // The front is needed only while it is the one frame older than the trail (its end point is
  // interpolated between it and the next).
  while (history_.size() >= 2 && snapshot.t - history_[1].t >= seconds_) {
    spare_.push_back(std::move(history_.front()));
    history_.pop_front();
  }
}

void TrailPass::draw(const Snapshot& snapshot, const View& view, const ColorScale& scale) {
  remember(snapshot);
  if (history_.size() < 2) return;
  batch_.clear();
  for (std::size_t i = 0; i < snapshot.x.size(); ++i)
    if (!(i < snapshot.fixed.size() && snapshot.fixed[i])) stroke(snapshot, i, view, scale);
  shapes_.draw(batch_, view.width(), view.height());
}

void TrailPass::stroke(const Snapshot& snapshot, std::size_t i, const View& view,
                       const ColorScale& scale) {
  const std::size_t last = history_.size() - 1;
  const Frame& now = history_[last];
  const double t = now.t;
  // Frames first..last lie within the trail; frame first - 1, when there is one, is older and
  // gives the end point by interpolation.
  const std::size_t first = t - history_.front().t > seconds_ ? 1 : 0;
  // Every stride-th frame back from now, the oldest within the trail always: at most
  // kMaxSegments segments whatever the frame rate.
  const std::size_t span = last - first;
  const std::size_t stride =
      std::max<std::size_t>(1, (span + kMaxSegments - 2) / (kMaxSegments - 1));

  const double period = snapshot.width > 0 ? snapshot.width : 0;
  // Unwrapped x relative to the current position, in world metres; pixels come after.
  auto world_x = [&](const Frame& frame) {
    return double{frame.x[i]} + (frame.laps[i] - now.laps[i]) * period;
  };
  points_.clear();
  ages_.clear();
  double length = 0;  // px along the trail
  // A trail stops one domain width behind the grain: further back it would lie over itself, a
  // line across the whole frame per lap that says nothing. A grain that fast fades out over the
  // time it took to cross the domain instead of over the trail's length.
  const double x_now = now.x[i];
  double fade = seconds_;  // s: the age at which the trail is transparent
  bool lapped = false;
  double last_x = x_now, last_y = now.y[i], last_age = 0;  // m, m, s: the point added last
  auto add = [&](double x, double y, double age) {
    if (period > 0 && std::abs(x - x_now) > period) {
      const double w =
          (period - std::abs(last_x - x_now)) / (std::abs(x - x_now) - std::abs(last_x - x_now));
      x = last_x + w * (x - last_x), y = last_y + w * (y - last_y);
      fade = age = last_age + w * (age - last_age);
      lapped = true;
    }
    const Point p{view.px(x), view.py(y)};
    if (!points_.empty()) length += std::hypot(p.x - points_.back().x, p.y - points_.back().y);
    points_.push_back(p);
    ages_.push_back(age);
    last_x = x, last_y = y, last_age = age;
  };
  for (std::size_t k = last;; k -= std::min(stride, k - first)) {
    const Frame& frame = history_[k];
    add(world_x(frame), frame.y[i], t - frame.t);
    if (k == first || lapped) break;
  }
  if (first == 1 && !lapped) {
    const Frame& older = history_[0];
    const Frame& newer = history_[1];
    const double w = (seconds_ - (t - newer.t)) / (newer.t - older.t);  // 0 at newer, 1 at older
    add(world_x(newer) + w * (world_x(older) - world_x(newer)),
        newer.y[i] + w * (double{older.y[i]} - newer.y[i]), seconds_);
  }
  // At rest, or creeping less than its own diameter: a bed of jiggling strokes would hide the
  // hops, and cost as much to draw as the hops themselves.
  if (length < std::max(1.0, snapshot.d[i] * view.scale())) return;

  const double width = std::max(1.0, kWidth * snapshot.d[i] * view.scale());
  const double half = 0.5 * width;
  // A flight is a smooth arc: joints within a quarter pixel of the line through their
  // neighbours go (llvmpipe pays per triangle, not per pixel), and the opacity goes on smoothly
  // along each segment from the age at one joint to the age at the other.
  const std::vector<bool> bends = simplified(points_, 0.25);
  // Joints a stroke width apart at least, so the strokes can meet end to end: overlapping ends
  // would blend twice and bead the trail. The oldest point stays, so the trail keeps its length.
  std::size_t kept = 1;
  for (std::size_t k = 1; k < points_.size(); ++k) {
    if (!bends[k]) continue;
    const Point a = points_[kept - 1], b = points_[k];
    const bool oldest = k + 1 == points_.size();
    if (std::hypot(b.x - a.x, b.y - a.y) >= width || oldest) {
      if (oldest && kept > 1 && std::hypot(b.x - a.x, b.y - a.y) < width) --kept;
      points_[kept] = b;
      ages_[kept] = ages_[k];
      ++kept;
    }
  }
  points_.resize(kept);
  ages_.resize(kept);

  // How far the strokes meeting at joint j run on past it: half * tan(turn / 2), which closes
  // the notch between butt ends on the outside of the bend, half a width at most (a square cap).
  auto join = [&](std::size_t j) {
    if (j == 0 || j + 1 >= points_.size()) return 0.0;
    const double ux = points_[j].x - points_[j - 1].x, uy = points_[j].y - points_[j - 1].y;
    const double vx = points_[j + 1].x - points_[j].x, vy = points_[j + 1].y - points_[j].y;
    const double cross = std::abs(ux * vy - uy * vx), dot = ux * vx + uy * vy;
    const double lengths = std::hypot(ux, uy) * std::hypot(vx, vy);
    // tan(turn / 2) = sin / (1 + cos)
    return cross < lengths + dot ? half * std::min(1.0, cross / (lengths + dot)) : half;
  };
  const double lap = period * view.scale();  // px: the domain is periodic in x
  const double reach = width + 1;            // px a stroke reaches beyond its ends' span
  const Rgba8 color = scale.color(scale.value(snapshot, i));
  // Opacity by age: the newest end kMaxAlpha, the oldest 0.
  auto aged = [&](double age) {
    Rgba8 c = color;
    c.a = static_cast<std::uint8_t>(
        std::lround(255 * kMaxAlpha * std::clamp(1 - age / fade, 0.0, 1.0)));
    return c;
  };
  for (std::size_t k = 1; k < points_.size(); ++k) {
    const Rgba8 newer = aged(ages_[k - 1]), older = aged(ages_[k]);
    if (newer.a == 0 && older.a == 0) continue;
    Point a = points_[k - 1], b = points_[k];
    if (std::max(a.y, b.y) + reach < 0 || std::min(a.y, b.y) - reach > view.height()) continue;
    // The copies of this segment, a domain width apart, that reach into the frame: both sides
    // of the boundary, and more when the trail is longer than the domain is wide.
    const double low = std::min(a.x, b.x) - reach, high = std::max(a.x, b.x) + reach;
    const Copies copies = periodic_copies(low, high, 0, view.width(), lap);
    const double dx = b.x - a.x, dy = b.y - a.y, d = std::hypot(dx, dy);
    if (d > width) {
      // Butt ends (line() adds half a width at each end: take it off first), run on past a
      // bend just far enough to close the notch on its outside, as a miter joint would.
      const double start = half - join(k - 1), end = half - join(k);
      a = {a.x + dx / d * start, a.y + dy / d * start};
      b = {b.x - dx / d * end, b.y - dy / d * end};
    }
    for (long copy = copies.first; copy <= copies.last; ++copy) {
      const double shift = static_cast<double>(copy) * lap;
      batch_.line({a.x + shift, a.y}, {b.x + shift, b.y}, width, newer, older);
    }
  }
}

}  // namespace saltation::render
