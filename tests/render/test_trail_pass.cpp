// render.trails: a fading stroke behind each moving grain, along its path over the last `trails`
// seconds of frames, and nothing where no grain went (ahead of it, across the periodic boundary,
// behind a grain at rest, from before a jump back in time).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "render/renderer.h"
#include "render/trail_pass.h"
#include "render/view.h"
#include "render_test_support.h"

namespace saltation::render {
namespace {

using testing::pixel;
using testing::small_section;

// One grain of 1 D in a 40 x 12 D domain running right at constant speed at 5 D, below the
// status line and colour bar; frames at `fps`.
struct Runner {
  double fps = 200;
  double speed = 0.04;  // m/s: 1 D per frame at 200 fps
  double x0_d = 10;     // D, position at t = 0
  RenderSection render = [] {
    RenderSection r = small_section();
    r.color_min = 0;
    r.color_max = 0.08;  // the speed sits mid-scale
    return r;
  }();

  Snapshot at(int frame) const {
    Snapshot s;
    s.d_mean = 200e-6;
    s.width = 40 * s.d_mean;
    s.height = 12 * s.d_mean;
    s.frame = frame;
    s.t = frame / fps;
    const double x = std::fmod(x0_d * s.d_mean + speed * s.t, s.width);
    testing::add_grain(s, x, 5 * s.d_mean, speed, 0, s.d_mean, false);
    return s;
  }
  /// The section with trails of `seconds`.
  RenderSection with_trails(double seconds) const {
    RenderSection r = render;
    r.trails = seconds;
    return r;
  }
  /// Renders frames 0..last with trails of `seconds`; returns the last.
  std::vector<std::uint8_t> run(double seconds, int last) const {
    Renderer renderer(with_trails(seconds));
    for (int k = 0; k < last; ++k) renderer.draw(at(k));
    return renderer.draw(at(last));
  }
  /// The same snapshot drawn by a renderer without trails.
  std::vector<std::uint8_t> plain(const Snapshot& snapshot) const {
    Renderer renderer(render);
    return renderer.draw(snapshot);
  }
};

const int kW = small_section().width, kH = small_section().height;  // px

/// Columns of row y where the two frames differ.
std::vector<int> changed_columns(const std::vector<std::uint8_t>& a,
                                 const std::vector<std::uint8_t>& b, int y) {
  std::vector<int> columns;
  for (int x = 0; x < kW; ++x)
    if (!(pixel(a, kW, x, y) == pixel(b, kW, x, y))) columns.push_back(x);
  return columns;
}

/// Pixels where the two frames differ, among those that reach into the box from (left, top) to
/// (right, bottom) (px) or, with `inside` false, among the others.
int changed(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b, double left,
            double right, double top, double bottom, bool inside = true) {
  int count = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const bool in = x + 1 > left && x < right && y + 1 > top && y < bottom;
      if (in == inside && !(pixel(a, kW, x, y) == pixel(b, kW, x, y))) ++count;
    }
  return count;
}

/// Opacity of `color` over white that gives `p`, read from the red channel (the farthest from
/// white in mid-scale viridis).
double opacity(Rgba8 p, Rgba8 color) {
  return (255.0 - p.r) / (255.0 - color.r);
}

void expect_trail_behind(const Runner& scene, double seconds, int last) {
  const auto frame = scene.run(seconds, last);
  const Snapshot now = scene.at(last);
  const auto plain = scene.plain(now);
  const View view(scene.render, now);
  const double cx = view.px(now.x[0]), cy = view.py(now.y[0]);
  const double radius = 0.5 * now.d[0] * view.scale();
  const double half_width = 0.5 * TrailPass::kWidth * now.d[0] * view.scale();
  // The oldest end is the grain's position `seconds` ago: speed * seconds behind it, in pixels.
  const double length = scene.speed * seconds * view.scale();
  ASSERT_GT(cx - length, 8);  // the whole trail is in the frame

  // Along the centre row the trail starts at its oldest end and runs up to the disk.
  const int row = static_cast<int>(cy);
  const std::vector<int> columns = changed_columns(frame, plain, row);
  ASSERT_FALSE(columns.empty());
  EXPECT_NEAR(columns.front(), cx - length, 1.5);
  EXPECT_LT(columns.back(), cx - radius + 1);  // the disk covers the newest end
  EXPECT_EQ(static_cast<int>(columns.size()), columns.back() - columns.front() + 1)
      << "a gap in the trail";
  // Nothing ahead of the grain, above or below the stroke, or anywhere else.
  EXPECT_EQ(changed(frame, plain, cx - length - 1, cx + 1, cy - half_width - 1, cy + half_width + 1,
                    false),
            0);

  // The grain's colour, partly transparent: most opaque (~kMaxAlpha) next to the grain, fading
  // to nothing at the oldest end, never more opaque further back.
  // (The grain's colour: its disk's centre, drawn as without trails; far enough from white in
  // every channel for the opacities read below.)
  const Rgba8 color = pixel(frame, kW, static_cast<int>(cx), row);
  ASSERT_EQ(color, pixel(plain, kW, static_cast<int>(cx), row));
  ASSERT_GT(255 - std::max({color.r, color.g, color.b}), 100);
  // (Columns clear of the disk's antialiased edge, which blends the grain's colour over it.)
  double previous = 0;
  for (const int x : columns) {
    if (x > cx - radius - 2) break;
    const Rgba8 p = pixel(frame, kW, x, row);
    const double alpha = opacity(p, color);
    EXPECT_GT(alpha, 0) << "column " << x;
    EXPECT_LE(alpha, TrailPass::kMaxAlpha + 0.02) << "column " << x;
    EXPECT_GE(alpha, previous - 0.02) << "column " << x;
    previous = alpha;
    // The hue is the grain's: the same opacity in every channel (to rounding).
    EXPECT_NEAR((255 - p.g) / (255.0 - color.g), alpha, 0.04) << "column " << x;
    EXPECT_NEAR((255 - p.b) / (255.0 - color.b), alpha, 0.04) << "column " << x;
  }
  EXPECT_GT(previous, 0.8 * TrailPass::kMaxAlpha);  // next to the disk
  EXPECT_LT(opacity(pixel(frame, kW, columns.front(), row), color), 0.1);
}

TEST(TrailPass, MovingGrainLeavesAFadingTrailOfItsPathLength) {
  expect_trail_behind(Runner{}, 0.05, 15);  // 10 frames of 1 D
}

TEST(TrailPass, TrailEndsBetweenFramesWhenItsLengthIsNoWholeNumberOfFrames) {
  expect_trail_behind(Runner{}, 0.047, 15);  // 9.4 frames
}

TEST(TrailPass, TrailKeepsItsLengthAtHighFrameRates) {
  Runner scene;
  scene.fps = 2000;  // 100 frames in the trail, 0.1 D apart: strided and merged
  expect_trail_behind(scene, 0.05, 150);
}

TEST(TrailPass, NoTrailsDrawsTheFrameAsWithoutTrails) {
  const Runner scene;
  const auto frame = scene.run(0, 15);
  EXPECT_EQ(frame, scene.plain(scene.at(15)));
}

TEST(TrailPass, RestingGrainLeavesNoTrail) {
  Runner scene;
  scene.speed = 0;
  EXPECT_EQ(scene.run(0.05, 15), scene.plain(scene.at(15)));
  // Jiggling by a twentieth of a pixel: less than a pixel of trail in all, drawn as none.
  RenderSection render = scene.with_trails(0.05);
  Renderer renderer(render);
  const double pixel_size = 1 / View(render, scene.at(0)).scale();  // m
  Snapshot s;
  for (int k = 0; k <= 15; ++k) {
    s = scene.at(k);
    s.x[0] += static_cast<float>((k % 2) * 0.05 * pixel_size);
    renderer.draw(s);
  }
  EXPECT_EQ(renderer.draw(s), scene.plain(s));
}

TEST(TrailPass, GrainCreepingLessThanItsDiameterLeavesNoTrail) {
  Runner scene;
  scene.speed = 0;
  RenderSection render = scene.with_trails(0.05);
  // Creeping along the bed: 0.8 of its own diameter over the trail's length (10 frames at
  // 200 frames/s), then 1.2.
  const double frames = render.trails * scene.fps;
  for (const double fraction : {0.8, 1.2}) {
    Renderer fresh(render);
    Snapshot s;
    for (int k = 0; k <= 15; ++k) {
      s = scene.at(k);
      s.x[0] += static_cast<float>(fraction * s.d[0] * k / frames);
      fresh.draw(s);
    }
    if (fraction < 1)
      EXPECT_EQ(fresh.draw(s), scene.plain(s)) << "a trail for a creeping grain";
    else
      EXPECT_NE(fresh.draw(s), scene.plain(s)) << "no trail for a grain that moved";
  }
}

TEST(TrailPass, FloorGrainsLeaveNoTrail) {
  const Runner scene;
  RenderSection render = scene.with_trails(0.05);
  Renderer renderer(render);
  Snapshot s;
  for (int k = 0; k <= 15; ++k) {
    s = scene.at(k);
    s.fixed[0] = 1;
    renderer.draw(s);
  }
  EXPECT_EQ(renderer.draw(s), scene.plain(s));
}

TEST(TrailPass, TrailAcrossThePeriodicBoundaryShowsOnBothSidesAndNotAcrossTheFrame) {
  Runner scene;
  scene.x0_d = 30;  // 15 D later at 45 D, that is 5 D: it crossed x = width 5 frames ago
  const auto frame = scene.run(0.05, 15);
  const Snapshot now = scene.at(15);
  const auto plain = scene.plain(now);
  const View view(scene.render, now);
  const double cx = view.px(now.x[0]), length = scene.speed * 0.05 * view.scale();
  const double radius = 0.5 * now.d[0] * view.scale();
  ASSERT_NEAR(cx, 5 * now.d_mean * view.scale(), 1e-3);
  const std::vector<int> columns =
      changed_columns(frame, plain, static_cast<int>(view.py(now.y[0])));
  ASSERT_FALSE(columns.empty());
  // From the left edge up to the disk, and from the right edge back to the oldest end.
  EXPECT_EQ(columns.front(), 0);
  EXPECT_EQ(columns.back(), kW - 1);
  int left = 0, right = 0;
  for (const int x : columns) (x < kW / 2 ? left : right) += 1;
  EXPECT_GT(left, cx - radius - 2);
  EXPECT_NEAR(right, length - cx, 1.5);
  // No stroke joins the two ends across the frame: nothing changed in its middle.
  EXPECT_EQ(changed(frame, plain, cx + radius + 2, kW - (length - cx) - 2, 0, kH), 0);
}

TEST(TrailPass, TrailOfAGrainFasterThanADomainWidthPerTrailEndsOneWidthBehindIt) {
  Runner scene;
  scene.speed = 0.24;             // m/s: 1.5 domain widths in 0.05 s, 6 D per frame
  scene.render.color_max = 0.48;  // mid-scale again
  const auto frame = scene.run(0.05, 15);
  const Snapshot now = scene.at(15);
  const View view(scene.render, now);
  const double cx = view.px(now.x[0]), radius = 0.5 * now.d[0] * view.scale();
  ASSERT_NEAR(cx, 20 * now.d_mean * view.scale(), 1e-3);
  const int row = static_cast<int>(view.py(now.y[0]));
  const Rgba8 color = pixel(frame, kW, static_cast<int>(cx), row);
  // One stroke, once round the domain: from transparent just ahead of the grain (where it was a
  // lap ago) back round to most opaque just behind it, never two laps over each other.
  double previous = 0;
  for (int k = static_cast<int>(cx + radius + 2); k <= static_cast<int>(cx - radius - 2) + kW;
       ++k) {
    const int x = k % kW;
    const double alpha = opacity(pixel(frame, kW, x, row), color);
    if (k == static_cast<int>(cx + radius + 2)) EXPECT_LT(alpha, 0.08);
    EXPECT_GE(alpha, previous - 0.02) << "column " << x;
    EXPECT_LE(alpha, TrailPass::kMaxAlpha + 0.02) << "column " << x;
    previous = alpha;
  }
  EXPECT_GT(previous, 0.8 * TrailPass::kMaxAlpha);
}

TEST(TrailPass, HistoryStartsOverWhenTimeGoesBackwards) {
  const Runner scene;
  RenderSection render = scene.with_trails(0.05);
  Renderer renderer(render);
  for (int k = 0; k <= 15; ++k) renderer.draw(scene.at(k));
  const Snapshot earlier = scene.at(4);  // a re-render from the start, a seek back
  EXPECT_EQ(renderer.draw(earlier), scene.plain(earlier));
  // ...and the trail grows again from there.
  const Snapshot next = scene.at(5);
  EXPECT_NE(renderer.draw(next), scene.plain(next));
}

TEST(TrailPass, HistoryStartsOverAfterAGapLongerThanTheTrail) {
  const Runner scene;
  RenderSection render = scene.with_trails(0.05);
  Renderer renderer(render);
  for (int k = 0; k <= 5; ++k) renderer.draw(scene.at(k));
  const Snapshot later = scene.at(17);  // 60 ms on: a seek forward
  EXPECT_EQ(renderer.draw(later), scene.plain(later));
}

TEST(TrailPass, HistoryStartsOverWhenTheGrainCountChanges) {
  const Runner scene;
  RenderSection render = scene.with_trails(0.05);
  Renderer renderer(render);
  for (int k = 0; k <= 14; ++k) renderer.draw(scene.at(k));
  Snapshot s = scene.at(15);
  testing::add_grain(s, 35 * s.d_mean, 8 * s.d_mean, 0, 0, s.d_mean, false);
  EXPECT_EQ(renderer.draw(s), scene.plain(s));
}

TEST(TrailPass, RedrawingAFrameKeepsItsTrail) {
  const Runner scene;
  RenderSection render = scene.with_trails(0.05);
  Renderer renderer(render);
  for (int k = 0; k < 15; ++k) renderer.draw(scene.at(k));
  const std::vector<std::uint8_t> first = renderer.draw(scene.at(15));
  EXPECT_EQ(renderer.draw(scene.at(15)), first);  // a paused live view drawing again
}

}  // namespace
}  // namespace saltation::render
