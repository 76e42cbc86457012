// The strokes' batch on the CPU (no GL): dashes are laid where they can show, in the places the
// walk along the whole polyline gives them.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "render/shape_pass.h"

namespace saltation::render {
namespace {

constexpr Rgba8 kInk{20, 40, 200, 255};

/// The vertices of the batch with x in [x0, x1], y in [y0, y1].
std::vector<ShapeBatch::Vertex> within(const ShapeBatch& batch, double x0, double x1, double y0,
                                       double y1) {
  std::vector<ShapeBatch::Vertex> kept;
  for (const auto& v : batch.vertices())
    if (v.x >= x0 && v.x <= x1 && v.y >= y0 && v.y <= y1) kept.push_back(v);
  return kept;
}

void expect_same_dashes(const ShapeBatch& a, const ShapeBatch& b, double x0, double x1) {
  const auto va = within(a, x0, x1, -100, 100), vb = within(b, x0, x1, -100, 100);
  ASSERT_EQ(va.size(), vb.size());
  ASSERT_GT(va.size(), 12u);
  for (std::size_t k = 0; k < va.size(); ++k) {
    EXPECT_NEAR(va[k].x, vb[k].x, 1e-3) << k;
    EXPECT_NEAR(va[k].y, vb[k].y, 1e-3) << k;
  }
}

// Robustness issue 15 (the trajectory fuzz): a profile value of 1e10 in a replayed trajectory
// put the log-law curve, which is dashed, 1e10 px out of the frame, and the walk laid a dash
// every few pixels all the way (at 1e30 it never ended: a step of 8 px no longer moved it on).
// Now a dashed stroke costs at most what one across the frame and its margin does, and the dashes
// that show are where they were.
TEST(ShapeBatch, ADashedLineFarOutOfTheFrameLaysOnlyTheDashesThatCanShow) {
  // Within [-64, 128] x [-32, 64] (the frame and a margin of its size): at most 192 px of
  // dashes and gaps of 4 px each, 6 vertices a dash.
  const std::size_t most = 6 * (192 / 8 + 2);
  ShapeBatch far(64, 32);
  far.polyline({{10, 10}, {1e7, 10}}, 2, kInk, 4);
  ASSERT_LE(far.vertices().size(), most);
  // The dashes inside the frame are those of the same line walked whole.
  ShapeBatch whole;
  whole.polyline({{10, 10}, {1e4, 10}}, 2, kInk, 4);
  expect_same_dashes(far, whole, 0, 64);
  // Coming in from far away, the phase is the one the walk would have reached.
  ShapeBatch from_far(64, 32), from_near;
  from_far.polyline({{-1e4 - 0.3, 20}, {50, 20}, {50, 30}}, 2, kInk, 4);
  from_near.polyline({{-1e4 - 0.3, 20}, {50, 20}, {50, 30}}, 2, kInk, 4);
  ASSERT_LE(from_far.vertices().size(), 2 * most);
  expect_same_dashes(from_far, from_near, 0, 64);

  // Lines across the frame from huge and infinite ends, and one that never comes near it.
  const auto start = std::chrono::steady_clock::now();
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : std::vector<std::pair<Point, Point>>{{{10, 10}, {1e30, 10}},
                                                                 {{-1e30, -1e30}, {1e30, 1e30}},
                                                                 {{10, 10}, {inf, 10}},
                                                                 {{10, 10}, {10, -inf}},
                                                                 {{1e30, 0}, {2e30, 1}}}) {
    ShapeBatch batch(64, 32);
    batch.polyline({a, b, {20, 20}}, 2, kInk, 4);
    EXPECT_LE(batch.vertices().size(), 3 * most) << a.x << " " << b.x;
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1);
}

// A polyline that stays in the frame is walked as it always was: the same vertices, bit for bit,
// as with bounds far beyond it.
TEST(ShapeBatch, ADashedLineInsideTheFrameIsLaidAsBefore) {
  const std::vector<Point> curve = {{1, 2}, {30.5, 7.25}, {63, 31}, {-20, 40}, {5, 5}};
  ShapeBatch framed(64, 32), unbounded;
  framed.polyline(curve, 1.5, kInk, 3);
  unbounded.polyline(curve, 1.5, kInk, 3);
  ASSERT_EQ(framed.vertices().size(), unbounded.vertices().size());
  for (std::size_t k = 0; k < framed.vertices().size(); ++k) {
    EXPECT_EQ(framed.vertices()[k].x, unbounded.vertices()[k].x) << k;
    EXPECT_EQ(framed.vertices()[k].y, unbounded.vertices()[k].y) << k;
  }
}

}  // namespace
}  // namespace saltation::render
