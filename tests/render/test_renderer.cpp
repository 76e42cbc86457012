// The Renderer draws what the snapshot says where the camera says: reference frame, grain
// colour and size, overlay positions.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "render/colormap.h"
#include "render/overlay_pass.h"
#include "render/png_io.h"
#include "render/renderer.h"
#include "render/view.h"
#include "render_test_support.h"

namespace saltation::render {
namespace {

using testing::difference;
using testing::pixel;
using testing::small_scene;
using testing::small_section;

// The reference frame: tests/render/reference/small_scene.png, the small scene with every
// overlay. Regenerate it after an intended change of the picture with
//   SALTATION_UPDATE_REFERENCES=1 ./build-render/tests/saltation_render_tests
// and look at it before committing.
TEST(Renderer, SmallSceneMatchesReferenceFrame) {
  Renderer renderer(small_section({"wind", "concentration", "momentum", "h0"}));
  const std::vector<std::uint8_t>& frame = renderer.draw(small_scene());
  const std::string reference =
      std::string(SALTATION_SOURCE_DIR) + "/tests/render/reference/small_scene.png";
  if (const char* update = std::getenv("SALTATION_UPDATE_REFERENCES"); update && *update == '1') {
    write_png(reference, frame, renderer.width(), renderer.height());
    GTEST_SKIP() << "wrote " << reference;
  }
  const Image expected = read_png(reference);
  ASSERT_EQ(expected.width, renderer.width());
  ASSERT_EQ(expected.height, renderer.height());

  // Tolerance: each channel within 2 of the reference at every pixel but 0.5 % of them, which
  // absorbs rounding differences of another llvmpipe or FreeType build at edges and glyphs but
  // not a moved, missing or recoloured element.
  int off = 0, worst = 0;
  for (int y = 0; y < renderer.height(); ++y)
    for (int x = 0; x < renderer.width(); ++x) {
      const int d = difference(pixel(frame, renderer.width(), x, y),
                               pixel(expected.rgba, expected.width, x, y));
      worst = std::max(worst, d);
      if (d > 2) ++off;
    }
  EXPECT_LE(off, renderer.width() * renderer.height() / 200) << "worst difference " << worst;
}

// One big grain of known speed, on its own in the lower middle of the frame.
struct LoneGrain {
  RenderSection render = small_section();
  Snapshot snapshot = [] {
    Snapshot s;
    s.d_mean = 200e-6;
    s.width = 40 * s.d_mean;
    s.height = 12 * s.d_mean;  // 12 px per D at 480 x 144
    testing::add_grain(s, 17.3 * s.d_mean, 3.7 * s.d_mean, 0.6, -0.8, 2.66 * s.d_mean, false);
    return s;
  }();
  LoneGrain() {
    render.color_min = 0;
    render.color_max = 2;  // m/s: speed 1 is mid-range
  }
};

TEST(Renderer, GrainIsDrawnInItsSpeedColourAtItsPosition) {
  LoneGrain scene;
  Renderer renderer(scene.render);
  const auto& frame = renderer.draw(scene.snapshot);
  const View view(scene.render, scene.snapshot);
  const double cx = view.px(scene.snapshot.x[0]), cy = view.py(scene.snapshot.y[0]);
  ASSERT_NEAR(cx, 17.3 * 12, 1e-3);  // 17.3 D at 12 px per D: the camera maps as it should
  ASSERT_NEAR(cy, 144 - 3.7 * 12, 1e-3);

  const Rgba8 expected = Colormap::viridis().at(0.5);  // |(0.6, -0.8)| = 1 m/s on 0..2
  EXPECT_EQ(pixel(frame, renderer.width(), static_cast<int>(cx), static_cast<int>(cy)), expected);
  // ...and nowhere else: a pixel two radii away is background.
  EXPECT_EQ(pixel(frame, renderer.width(), static_cast<int>(cx + 22), static_cast<int>(cy)),
            kBackground);
}

TEST(Renderer, GrainIsDrawnAtItsTrueDiameter) {
  LoneGrain scene;
  Renderer renderer(scene.render);
  const auto& frame = renderer.draw(scene.snapshot);
  const View view(scene.render, scene.snapshot);
  const double cx = view.px(scene.snapshot.x[0]), cy = view.py(scene.snapshot.y[0]);
  const double diameter = scene.snapshot.d[0] * view.scale();  // 21.28 px
  const Rgba8 grain = Colormap::viridis().at(0.5);
  // A pixel counts as grain when it is nearer the grain's colour than the background's.
  auto is_grain = [&](int x, int y) {
    const Rgba8 p = pixel(frame, renderer.width(), x, y);
    return difference(p, grain) < difference(p, kBackground);
  };
  // Scan two diameters around the centre (the status line is further up the same column).
  int across = 0, down = 0;
  const int reach = static_cast<int>(diameter);
  for (int k = -reach; k <= reach; ++k) {
    across += is_grain(static_cast<int>(cx) + k, static_cast<int>(cy));
    down += is_grain(static_cast<int>(cx), static_cast<int>(cy) + k);
  }
  EXPECT_NEAR(across, diameter, 1.0);
  EXPECT_NEAR(down, diameter, 1.0);
}

TEST(Renderer, FloorGrainsAreGrey) {
  LoneGrain scene;
  scene.snapshot.fixed[0] = 1;
  Renderer renderer(scene.render);
  const auto& frame = renderer.draw(scene.snapshot);
  const View view(scene.render, scene.snapshot);
  EXPECT_EQ(pixel(frame, renderer.width(), static_cast<int>(view.px(scene.snapshot.x[0])),
                  static_cast<int>(view.py(scene.snapshot.y[0]))),
            kFloorGrey);
}

TEST(Renderer, GrainAcrossThePeriodicBoundaryShowsOnBothSides) {
  LoneGrain scene;
  scene.snapshot.x[0] = static_cast<float>(0.2 * scene.snapshot.d_mean);  // sticks out left
  Renderer renderer(scene.render);
  const auto& frame = renderer.draw(scene.snapshot);
  const int row = static_cast<int>(View(scene.render, scene.snapshot).py(scene.snapshot.y[0]));
  const Rgba8 grain = Colormap::viridis().at(0.5);
  EXPECT_EQ(pixel(frame, renderer.width(), 2, row), grain);
  EXPECT_EQ(pixel(frame, renderer.width(), renderer.width() - 3, row), grain);
}

TEST(Renderer, ViewWiderThanTheBoxShowsItsCopiesFadedAndItsEdges) {
  LoneGrain scene;            // a 40 D box
  scene.render.view_x = -40;  // three boxes side by side: a copy, the box, a copy
  scene.render.view_width = 120;
  Renderer renderer(scene.render);
  const auto& frame = renderer.draw(scene.snapshot);
  const View view(scene.render, scene.snapshot);
  const int row = static_cast<int>(view.py(scene.snapshot.y[0]));
  const double x = scene.snapshot.x[0], w = scene.snapshot.width;
  const Rgba8 grain = Colormap::viridis().at(0.5);
  const Rgba8 in_box = pixel(frame, renderer.width(), static_cast<int>(view.px(x)), row);
  EXPECT_EQ(in_box, grain);
  for (const double shift : {-w, w}) {
    const Rgba8 copy = pixel(frame, renderer.width(), static_cast<int>(view.px(x + shift)), row);
    EXPECT_NE(copy, grain) << "the copy at " << shift / w << " box widths is not faded";
    EXPECT_GT(copy.r + copy.g + copy.b, grain.r + grain.g + grain.b + 150);  // towards white
    EXPECT_LT(difference(copy, kBackground), 255) << "the copy is not drawn";
  }
  // The box's edges, dark lines at x = 0 and x = w, low in the frame (under the header).
  const int low = renderer.height() - 3;
  for (const double edge : {0.0, w})
    EXPECT_GT(difference(pixel(frame, renderer.width(), static_cast<int>(view.px(edge)), low),
                         kBackground),
              60)
        << "no edge at x = " << edge;
}

// The trajectory fuzz (robustness issue 15): a replayed grain of 1e5 m in the 8 mm box was drawn
// once per box width it spans, disk and trail (10^7 quads a frame: a replay that never ended),
// and a view of 10^9 boxes drew an edge per box. Wild grains and views draw at most kMostCopies
// copies; a grain that is nowhere (not finite) is not drawn.
TEST(Renderer, WildGrainsAndViewsAreDrawnInTime) {
  const auto start = std::chrono::steady_clock::now();
  LoneGrain scene;
  scene.render.trails = 0.05;
  scene.render.overlays = {"h0"};
  const float inf = std::numeric_limits<float>::infinity(), nan = std::nanf("");
  const float huge = std::numeric_limits<float>::max();
  Renderer renderer(scene.render);
  Snapshot s = scene.snapshot;
  double t = 0;
  auto draw = [&](Snapshot frame) {
    frame.t = t += 0.01;
    EXPECT_NO_THROW(renderer.draw(frame));
  };
  for (const float d : {1e5f, huge, inf, nan, -1.0f}) {
    Snapshot frame = s;
    frame.d[0] = d;
    draw(s), draw(frame);  // a trail from the grain as it was to the wild one
  }
  for (float* v : {&s.x[0], &s.y[0]})
    for (const float value : {1e30f, -huge, inf, nan}) {
      Snapshot frame = s;
      *(v == &s.x[0] ? &frame.x[0] : &frame.y[0]) = value;
      draw(s), draw(frame);
    }
  // A view a billion boxes wide, and one far away.
  for (const auto& [x, width] : std::vector<std::pair<double, double>>{{0, 4e10}, {1e300, 40}}) {
    RenderSection render = scene.render;
    render.view_x = x, render.view_width = width;
    Renderer wide(render);
    EXPECT_NO_THROW(wide.draw(scene.snapshot)) << x << " " << width;
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30);
}

TEST(Renderer, DivergingMapGivesPaleGrainsADarkRim) {
  LoneGrain scene;
  scene.snapshot.vx[0] = 0, scene.snapshot.vy[0] = 0;  // the map's pale middle
  scene.render.color_by = "vx";
  scene.render.color_min = -1, scene.render.color_max = 1;
  Renderer renderer(scene.render);
  const auto& frame = renderer.draw(scene.snapshot);
  const View view(scene.render, scene.snapshot);
  const int cx = static_cast<int>(view.px(scene.snapshot.x[0]));
  const int cy = static_cast<int>(view.py(scene.snapshot.y[0]));
  const int r = static_cast<int>(0.5 * scene.snapshot.d[0] * view.scale());
  const Rgba8 centre = pixel(frame, renderer.width(), cx, cy);
  EXPECT_EQ(centre, Colormap::coolwarm().at(0.5));
  // The outermost fully covered pixel (1.06 px inside the true edge) is clearly darker.
  const Rgba8 rim = pixel(frame, renderer.width(), cx + r, cy);
  EXPECT_LT(rim.g + 60, centre.g);
}

TEST(Renderer, WindOverlayPassesThroughTheProfileValues) {
  // Linear profiles, so the curve is straight between nodes and easy to predict anywhere.
  Snapshot s;
  s.d_mean = 200e-6;
  s.width = 40 * s.d_mean;
  s.height = 12 * s.d_mean;
  s.h0 = 1 * s.d_mean;
  for (int k = 0; k <= 48; ++k) {
    const double y = 0.25 * k * s.d_mean;
    s.profile_y.push_back(static_cast<float>(y));
    s.wind_u.push_back(static_cast<float>(std::max(0.0, 600 * (y - s.h0))));  // m/s
    s.wind_u_log.push_back(static_cast<float>(std::max(0.0, 1500 * (y - s.h0))));
  }
  const RenderSection render = small_section({"wind"});
  Renderer renderer(render);
  const auto& frame = renderer.draw(s);
  const View view(render, s);
  const ProfileAxis& axis = renderer.layout().wind;
  // Full scale: the log profile at the top of the frame, 1500 * 11 D = 3.3 m/s, rounded up to
  // 4 m/s, over 40 % of the width.
  ASSERT_DOUBLE_EQ(axis.full_scale, 4);
  ASSERT_NEAR(axis.x(axis.full_scale) - axis.anchor, 0.4 * render.width, 1e-9);

  for (const int row : {75, 90, 105}) {
    ASSERT_GT(row, renderer.layout().plot_top);
    const double y = view.top() - (row + 0.5) / view.scale();  // world height of the row centre
    const double expected_x = axis.x(600 * (y - s.h0));
    // The ink-weighted centre of the stroke in this row, searched within 8 px of the prediction.
    double ink = 0, moment = 0;
    for (int x = static_cast<int>(expected_x) - 8; x <= static_cast<int>(expected_x) + 8; ++x) {
      const double darkness = 255 - pixel(frame, render.width, x, row).g;
      ink += darkness;
      moment += darkness * (x + 0.5);
    }
    ASSERT_GT(ink, 255) << "no curve near x = " << expected_x << " in row " << row;
    EXPECT_NEAR(moment / ink, expected_x, 1.0) << "row " << row;
  }
}

TEST(Renderer, WindAxisCoversTheRunsLargestShearVelocity) {
  Snapshot s = small_scene();
  const RenderSection render = small_section({"wind"});
  Renderer plain(render);
  plain.draw(s);
  // A lesson that will raise u* to 2.5 times its start: the axis makes room from the start.
  s.u_star_max = 2.5 * s.u_star;
  Renderer planned(render);
  planned.draw(s);
  const double top = plain.layout().wind.full_scale;
  EXPECT_GT(planned.layout().wind.full_scale, 2 * top);
  EXPECT_LE(planned.layout().wind.full_scale, round_up(2.5 * top));
}

TEST(Renderer, ColourRangeIsFixedAtTheFirstFrameUnlessUnlocked) {
  Snapshot s = small_scene();
  s.u_star = s.u_star_max = 0.5;  // 4 u* = 2 m/s
  Renderer renderer(small_section());
  renderer.draw(s);
  ASSERT_TRUE(renderer.color_range());
  EXPECT_EQ(*renderer.color_range(), (ColorRange{0, 2}));
  for (float& v : s.vx) v *= 5;
  renderer.draw(s);
  EXPECT_EQ(*renderer.color_range(), (ColorRange{0, 2}));
  // Unlocked, it follows each frame's grains; locked again, it keeps the last, rounded out.
  renderer.lock_color_range(false);
  renderer.draw(s);
  const ColorRange followed = ColorScale::frame_range(ColorScale::Quantity::kSpeed, s);
  EXPECT_EQ(*renderer.color_range(), followed);
  renderer.lock_color_range(true);
  renderer.draw(s);
  EXPECT_EQ(*renderer.color_range(), (ColorRange{0, round_up(followed.max)}));
}

// Where two frames of the same size differ: the bounding box and count of the pixels.
struct Changed {
  int count = 0, top = 1 << 30, bottom = -1, left = 1 << 30, right = -1;
  void add(int x, int y) {
    ++count;
    top = std::min(top, y), bottom = std::max(bottom, y);
    left = std::min(left, x), right = std::max(right, x);
  }
};

// All changed pixels, and those turned to ink (the caption's glyphs: its backing over the white
// background changes nothing, so the glyphs are what says where and how large it is).
std::pair<Changed, Changed> changed(const std::vector<std::uint8_t>& before,
                                    const std::vector<std::uint8_t>& after, int width, int height) {
  Changed all, ink;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Rgba8 a = pixel(before, width, x, y), b = pixel(after, width, x, y);
      if (difference(a, b) == 0) continue;
      all.add(x, y);
      if (difference(b, kInk) < 60) ink.add(x, y);
    }
  return {all, ink};
}

TEST(Renderer, CaptionIsACentredRowUnderTheHeaderSizedWithTheFrame) {
  int ink_height_384 = 0;
  for (const auto& [width, height] :
       {std::pair{480, 144}, std::pair{640, 384}, std::pair{1280, 768}}) {
    SCOPED_TRACE(std::to_string(width) + " x " + std::to_string(height));
    RenderSection render = small_section({"wind", "h0"});
    render.width = width;
    render.height = height;
    Renderer renderer(render);
    const Snapshot plain = small_scene();
    Snapshot captioned = plain;
    captioned.caption = "perturbation at t = 9 s";
    const std::vector<std::uint8_t> without = renderer.draw(plain);
    const double header = renderer.layout().plot_top;
    const std::vector<std::uint8_t> with = renderer.draw(captioned);
    const double captioned_header = renderer.layout().plot_top;
    const auto [all, ink] = changed(without, with, width, height);
    ASSERT_GT(ink.count, 0) << "no caption drawn";
    // A row of its own between the header and the plot, which moves down to make room.
    EXPECT_GE(all.top, header - 1);
    EXPECT_LT(all.bottom, captioned_header);
    EXPECT_LT(captioned_header, 0.6 * height);
    EXPECT_NEAR(0.5 * (ink.left + ink.right), 0.5 * width, 0.01 * width);  // centred
    const int ink_height = ink.bottom - ink.top + 1;
    if (height == 384) ink_height_384 = ink_height;
    if (height == 768) EXPECT_NEAR(ink_height, 2.0 * ink_height_384, 3);  // scales with the frame
    // Drawing a caption leaves nothing behind: the next frame without one is as before.
    EXPECT_EQ(renderer.draw(plain), without);
  }
}

TEST(Renderer, EmptyCaptionDrawsNothing) {
  Renderer renderer(small_section({"wind", "h0"}));
  const std::vector<std::uint8_t> before = renderer.draw(small_scene());
  Snapshot s = small_scene();
  s.caption = "";
  EXPECT_EQ(renderer.draw(s), before);
}

TEST(Renderer, UnknownColourQuantityOrOverlayIsRefused) {
  RenderSection render = small_section();
  render.color_by = "temperature";
  EXPECT_THROW(Renderer{render}, std::runtime_error);
  render = small_section({"vorticity"});
  EXPECT_THROW(Renderer{render}, std::runtime_error);
}

// llvmpipe reads LP_NUM_THREADS when the process makes its first context: a replay asks for a
// thread per core, a renderer beside a simulation for one, and the user's own setting wins.
TEST(Renderer, RasterThreadsGoToLlvmpipeUnlessTheUserSetThem) {
  const RenderSection render = small_section();
  ::unsetenv("LP_NUM_THREADS");
  { Renderer replay(render, /*raster_threads=*/0); }
  ASSERT_NE(std::getenv("LP_NUM_THREADS"), nullptr);
  EXPECT_EQ(std::string(std::getenv("LP_NUM_THREADS")),
            std::to_string(std::max(1u, std::thread::hardware_concurrency())));
  ::setenv("LP_NUM_THREADS", "3", 1);
  { Renderer beside(render, /*raster_threads=*/1); }
  EXPECT_EQ(std::string(std::getenv("LP_NUM_THREADS")), "3");
}

}  // namespace
}  // namespace saltation::render
