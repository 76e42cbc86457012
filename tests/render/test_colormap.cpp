// The colour maps are the published ones and behave as perceptual maps should.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/colormap.h"
#include "render_test_support.h"

namespace saltation::render {
namespace {

/// CIELAB lightness L* of an sRGB colour (D65).
double lightness(Rgba8 c) {
  auto linear = [](double v) {
    v /= 255;
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  const double y = 0.2126 * linear(c.r) + 0.7152 * linear(c.g) + 0.0722 * linear(c.b);
  return y > 0.008856 ? 116 * std::cbrt(y) - 16 : 903.3 * y;
}

TEST(Colormap, ViridisHasItsPublishedEnds) {
  // matplotlib's _viridis_data[0] and [255], times 255, rounded.
  EXPECT_EQ(Colormap::viridis().at(0), (Rgba8{68, 1, 84, 255}));
  EXPECT_EQ(Colormap::viridis().at(1), (Rgba8{253, 231, 37, 255}));
}

TEST(Colormap, ViridisLightnessRisesSteadily) {
  // Perceptually uniform and sequential: L* climbs from dark to light by steps of nearly one
  // size (every 8th entry; neighbours can tie after rounding to 8 bits).
  const Colormap& map = Colormap::viridis();
  auto entry = [&](int i) { return map.at((i + 0.5) / 256); };
  const double mean_step = (lightness(entry(248)) - lightness(entry(0))) / 31;
  EXPECT_NEAR(lightness(entry(0)), 15, 1);
  EXPECT_NEAR(lightness(entry(255)), 91, 1);
  for (int i = 8; i < 256; i += 8)
    EXPECT_NEAR(lightness(entry(i)) - lightness(entry(i - 8)), mean_step, 0.25 * mean_step)
        << "entries " << i - 8 << ".." << i;
}

TEST(Colormap, CoolwarmIsBlueToRedThroughLightGrey) {
  const Colormap& map = Colormap::coolwarm();
  EXPECT_EQ(map.at(0), (Rgba8{59, 76, 192, 255}));  // Moreland's end colours
  EXPECT_EQ(map.at(1), (Rgba8{180, 4, 38, 255}));
  const Rgba8 middle = map.at(0.5);
  EXPECT_LE(std::abs(middle.r - middle.b), 3);  // nearly grey
  // Lightness peaks in the middle and falls alike to both sides: no side looks stronger.
  for (double t = 0.05; t < 0.5; t += 0.05)
    EXPECT_NEAR(lightness(map.at(0.5 - t)), lightness(map.at(0.5 + t)), 2.0) << t;
  EXPECT_GT(lightness(middle), lightness(map.at(0.25)));
}

TEST(Colormap, LookupFollowsMatplotlibAndClamps) {
  const Colormap& map = Colormap::viridis();
  EXPECT_EQ(map.at(-3), map.at(0));
  EXPECT_EQ(map.at(7), map.at(1));
  EXPECT_EQ(map.at(std::nan("")), map.at(0));
  EXPECT_EQ(map.at(0.5), map.at(128.0 / 256));  // entry floor(256 t)
  EXPECT_NE(map.at(0.5), map.at(127.9 / 256));
}

TEST(Colormap, MalformedTableIsRefused) {
  EXPECT_THROW(Colormap("short", "0,0,0\n1,1,1\n"), std::runtime_error);
  EXPECT_THROW(Colormap("bad", "0,0,2\n"), std::runtime_error);
}

TEST(ColorScale, FrameRangeEndsAtTheFastestMovingGrain) {
  const Snapshot s = testing::small_scene();
  double fastest = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (!s.fixed[i]) fastest = std::max(fastest, std::hypot(double{s.vx[i]}, double{s.vy[i]}));
  const ColorRange speed = ColorScale::frame_range(ColorScale::Quantity::kSpeed, s);
  EXPECT_DOUBLE_EQ(speed.min, 0);
  EXPECT_DOUBLE_EQ(speed.max, fastest);
  const ColorRange vx = ColorScale::frame_range(ColorScale::Quantity::kVx, s);
  EXPECT_DOUBLE_EQ(vx.min, -vx.max);  // symmetric, so zero sits at the map's middle
}

TEST(ColorScale, RunRangeIsRoundMultiplesOfTheLargestShearVelocity) {
  Snapshot s = testing::small_scene();
  s.u_star = 0.3;
  s.u_star_max = 0.665;  // theta = 0.1 for 200 um quartz: 4 u* = 2.66 -> 3 m/s
  RenderSection render = testing::small_section();
  EXPECT_EQ(ColorScale::run_range(render, s), (ColorRange{0, 3}));
  render.color_by = "vx";
  EXPECT_EQ(ColorScale::run_range(render, s), (ColorRange{-3, 3}));
  render.color_by = "vy";  // 2 u* = 1.33 -> 1.5
  EXPECT_EQ(ColorScale::run_range(render, s), (ColorRange{-1.5, 1.5}));
  render.color_by = "height";  // the top wall above h0, rounded up
  EXPECT_EQ(ColorScale::run_range(render, s).max, round_up(s.height - s.h0));
  // Without a planned maximum, u* itself.
  s.u_star_max = 0;
  render.color_by = "speed";  // 4 x 0.3 = 1.2 -> 1.5
  EXPECT_EQ(ColorScale::run_range(render, s), (ColorRange{0, 1.5}));
  // A given range wins.
  render.color_min = 0.5, render.color_max = 0.7;
  EXPECT_EQ(ColorScale::run_range(render, s), (ColorRange{0.5, 0.7}));
}

TEST(ColorScale, RunRangeWithoutWindComesFromTheFirstFrameRounded) {
  Snapshot s = testing::small_scene();
  s.u_star = s.u_star_max = 0;
  const double fastest = ColorScale::frame_range(ColorScale::Quantity::kSpeed, s).max;
  EXPECT_EQ(ColorScale::run_range(testing::small_section(), s).max, round_up(fastest));
  // All at rest: one unit, not a collapsed scale that shows creeping grains at full colour.
  for (float& v : s.vx) v = 1e-9f;
  for (float& v : s.vy) v = 0;
  const ColorRange rest = ColorScale::run_range(testing::small_section(), s);
  EXPECT_EQ(ColorScale("speed", rest).max(), round_up(1e-9));
  EXPECT_EQ(ColorScale("speed", {0, 0}).max(), 1);
}

TEST(ColorScale, RoundUpTakesTheNextReadableNumber) {
  EXPECT_DOUBLE_EQ(round_up(2.66), 3);
  EXPECT_DOUBLE_EQ(round_up(3), 3);
  EXPECT_DOUBLE_EQ(round_up(0.84), 1);
  EXPECT_DOUBLE_EQ(round_up(12.7), 15);
  EXPECT_DOUBLE_EQ(round_up(0.0131), 0.015);
  EXPECT_DOUBLE_EQ(round_up(81), 100);
  EXPECT_EQ(round_up(0), 0);
  EXPECT_EQ(round_up(-1), 0);
}

TEST(ColorScale, TicksAreRoundAndWithinTheCount) {
  using V = std::vector<double>;
  EXPECT_EQ(ColorScale("speed", {0, 2.5}).ticks(6), (V{0, 0.5, 1, 1.5, 2, 2.5}));
}

}  // namespace
}  // namespace saltation::render
