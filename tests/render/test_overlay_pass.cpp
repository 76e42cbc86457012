// The header holds at any size: with every overlay, a title and a caption, no text box overlaps
// another, every label stays inside the frame, and no curve pixel falls inside a text box.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "render/overlay_pass.h"
#include "render/renderer.h"
#include "render_test_support.h"

namespace saltation::render {
namespace {

using testing::pixel;

/// The benchmark's scene with the grains in flight taken out, so that every saturated pixel
/// in the header can only be a curve or the colour bar.
Snapshot bed_only() {
  const Snapshot s = testing::saltation_snapshot(500, 250, 75, 3);
  Snapshot kept = testing::grains_below(s, 2 * s.d_mean);
  kept.caption = "The wind lifts the first grains";
  return kept;
}

int chroma(Rgba8 c) {
  return std::max({c.r, c.g, c.b}) - std::min({c.r, c.g, c.b});
}

class Layout : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(Layout, TextNeverOverlapsTextAndCurvesStayOutOfIt) {
  RenderSection render;
  render.enabled = true;
  std::tie(render.width, render.height) = GetParam();
  render.overlays = {"wind", "concentration", "momentum", "h0"};
  render.title = "Saltation at theta = 0.1";
  render.fps = 1000;  // a slow-motion entry in the status line as well
  Renderer renderer(render);
  const Snapshot snapshot = bed_only();
  const std::vector<std::uint8_t>& frame = renderer.draw(snapshot);
  const FrameLayout& layout = renderer.layout();

  // Every overlay got its axis, and the header stops well above the bed.
  EXPECT_GT(layout.wind.full_scale, 0);
  EXPECT_GT(layout.concentration.full_scale, 0);
  EXPECT_GT(layout.momentum.full_scale, 0);
  ASSERT_GE(layout.text.size(), 20u);  // title, status, caption, legend, ticks, names
  EXPECT_LT(layout.plot_top, 0.6 * render.height);

  for (std::size_t a = 0; a < layout.text.size(); ++a) {
    const Box& box = layout.text[a];
    EXPECT_GE(box.left, 0) << a;
    EXPECT_LE(box.right, render.width) << a;
    EXPECT_GE(box.top, 0) << a;
    EXPECT_LE(box.bottom, layout.plot_top) << a << ": text below the header";
    for (std::size_t b = a + 1; b < layout.text.size(); ++b)
      EXPECT_FALSE(box.overlaps(layout.text[b]))
          << "text boxes " << a << " [" << box.left << ", " << box.right << "] x [" << box.top
          << ", " << box.bottom << "] and " << b << " [" << layout.text[b].left << ", "
          << layout.text[b].right << "] x [" << layout.text[b].top << ", " << layout.text[b].bottom
          << "]";
  }
  // Text is grey, even over the translucent header band and its halo; a tinted pixel inside a
  // text box could only be a curve crossing it.
  int crossings = 0;
  for (const Box& box : layout.text)
    for (int y = static_cast<int>(box.top); y < static_cast<int>(box.bottom); ++y)
      for (int x = static_cast<int>(box.left); x < static_cast<int>(box.right); ++x)
        if (chroma(pixel(frame, render.width, x, y)) > 3) ++crossings;
  EXPECT_EQ(crossings, 0);

  // The curves are there, below the header: saturated pixels of each ink in the plot.
  auto count_near = [&](Rgba8 ink) {
    int n = 0;
    for (int y = static_cast<int>(layout.plot_top); y < render.height; ++y)
      for (int x = 0; x < render.width; ++x)
        if (testing::difference(pixel(frame, render.width, x, y), ink) < 30) ++n;
    return n;
  };
  EXPECT_GT(count_near(kWindInk), 50);
  EXPECT_GT(count_near(kConcentrationInk), 50);
  EXPECT_GT(count_near(kMomentumInk), 50);
  EXPECT_GT(count_near(kBedInk), 50);
}

INSTANTIATE_TEST_SUITE_P(Sizes, Layout,
                         ::testing::Values(std::pair{1920, 576}, std::pair{1920, 1080},
                                           std::pair{1024, 1024}, std::pair{1280, 720},
                                           std::pair{800, 600}, std::pair{640, 360}),
                         [](const auto& info) {
                           return std::to_string(info.param.first) + "x" +
                                  std::to_string(info.param.second);
                         });

TEST(Layout, ProfileScalesAreFixedForTheRun) {
  RenderSection render = testing::small_section({"wind", "concentration", "momentum"});
  Renderer renderer(render);
  Snapshot s = testing::small_scene();
  renderer.draw(s);
  const FrameLayout first = renderer.layout();
  // A gustier frame later in the run: the wind axis stays; the momentum axis follows the
  // averaged profile in round steps, down and up.
  for (float& u : s.wind_u_log) u *= 1.3f;
  for (float& m : s.momentum) m *= 0.5f;
  s.t += 0.2;  // four averaging times of the momentum curve
  renderer.draw(s);
  EXPECT_EQ(renderer.layout().wind.full_scale, first.wind.full_scale);
  EXPECT_LT(renderer.layout().momentum.full_scale, first.momentum.full_scale);
  for (float& m : s.momentum) m *= 10.0f;
  s.t += 0.2;
  renderer.draw(s);
  EXPECT_GT(renderer.layout().momentum.full_scale, first.momentum.full_scale);
}

}  // namespace
}  // namespace saltation::render

namespace saltation::render {
namespace {

TEST(ProfileAverage, IsAnExponentialMeanOverItsTimeAndStartsOverOnASeek) {
  ProfileAverage average(0.05);
  average.add(1.0, {1.0f, 2.0f, NAN});
  EXPECT_EQ(average.values()[0], 1.0f);          // the first frame as it is
  EXPECT_TRUE(std::isnan(average.values()[2]));  // a gap stays a gap
  // One averaging time later, e^-1 of the old value remains.
  average.add(1.05, {3.0f, NAN, 4.0f});
  const double keep = std::exp(-1.0);
  EXPECT_NEAR(average.values()[0], keep * 1 + (1 - keep) * 3, 1e-6);
  EXPECT_EQ(average.values()[1], 2.0f);  // a missing node holds its mean
  EXPECT_EQ(average.values()[2], 4.0f);  // and a node's first value is taken as it is
  // Back in time (a replay), or after a long gap: the mean starts over.
  average.add(0.5, {7.0f, 7.0f, 7.0f});
  EXPECT_EQ(average.values()[0], 7.0f);
  average.add(0.5 + 10 * 0.05 + 0.01, {9.0f, 9.0f, 9.0f});
  EXPECT_EQ(average.values()[0], 9.0f);
}

// A trajectory with infinite velocities (robustness issue, item 13) reached number() with inf,
// which has no exponent to cut at, and the header died in std::string's constructor.
TEST(OverlayPass, NumbersThatAreNotFiniteAreWrittenNotCrashedOn) {
  RenderSection render = testing::small_section({"wind", "momentum"});
  Renderer renderer(render);
  Snapshot s = testing::small_scene();
  s.q_tilde = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(renderer.draw(s));
  s.q_tilde = std::numeric_limits<double>::quiet_NaN();
  s.momentum.assign(s.momentum.size(), -std::numeric_limits<float>::infinity());
  EXPECT_NO_THROW(renderer.draw(s));
}

// The trajectory fuzz (robustness issue 15): a log-law wind of 1e10 m/s at one node, or a node
// at -3.4e38 m, in a replayed frame put the dashed log-law curve that far out of the frame, and
// its dashes were laid all the way (a render that never ended). They are laid where they show.
TEST(OverlayPass, AProfileNodeFarOutOfTheFrameIsDrawnInTime) {
  RenderSection render = testing::small_section({"wind", "concentration", "momentum", "h0"});
  Renderer renderer(render);
  Snapshot s = testing::small_scene();
  renderer.draw(s);
  const auto start = std::chrono::steady_clock::now();
  const std::size_t k = s.profile_y.size() / 2;
  for (float v : {1e7f, 1e10f, 1e30f, -std::numeric_limits<float>::max()}) {
    Snapshot wild = s;
    wild.t += 0.01;
    wild.wind_u_log[k] = v;
    EXPECT_NO_THROW(renderer.draw(wild)) << v;
    wild.wind_u_log = s.wind_u_log;
    wild.profile_y[k] = v;
    wild.t += 0.01;
    EXPECT_NO_THROW(renderer.draw(wild)) << v;
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20);
}

}  // namespace
}  // namespace saltation::render
