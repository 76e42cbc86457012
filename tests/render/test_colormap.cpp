// The colour maps are the published ones and behave as perceptual maps should.
#include "render/colormap.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace saltation::render
