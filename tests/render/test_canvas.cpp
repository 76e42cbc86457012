// The figures' canvas: strokes, markers and text land where asked, in the order given, and the
// PNG holds what was drawn.
#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <vector>

#include "render/canvas.h"
#include "render/png_io.h"
#include "render_test_support.h"

namespace saltation::render {
namespace {

using testing::difference;
using testing::pixel;

constexpr Rgba8 kWhite{255, 255, 255, 255};
constexpr Rgba8 kRed{220, 20, 20, 255};
constexpr Rgba8 kBlue{20, 40, 200, 255};
constexpr Rgba8 kBlack{0, 0, 0, 255};

/// The box of the pixels that differ from the background, or an empty one.
Box inked(const std::vector<std::uint8_t>& rgba, int width, int height, Rgba8 background,
          int threshold = 40) {
  int x0 = INT_MAX, y0 = INT_MAX, x1 = -1, y1 = -1;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if (difference(pixel(rgba, width, x, y), background) > threshold)
        x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  if (x1 < 0) return {};
  return {double(x0), double(y0), double(x1 + 1), double(y1 + 1)};
}

TEST(Canvas, StartsWithItsBackground) {
  Canvas canvas(24, 16, {10, 200, 30, 255});
  const auto& rgba = canvas.pixels();
  ASSERT_EQ(rgba.size(), 24u * 16 * 4);
  EXPECT_EQ(difference(pixel(rgba, 24, 0, 0), {10, 200, 30, 255}), 0);
  EXPECT_EQ(difference(pixel(rgba, 24, 23, 15), {10, 200, 30, 255}), 0);
}

TEST(Canvas, ALineCoversItsPixelsAndNoOthers) {
  Canvas canvas(64, 32);
  // One pixel wide along the centre of row 16, from x = 10.2 to 49.8: with its squared ends,
  // 9.7 to 50.3, over the centres of columns 10 to 49.
  canvas.line({10.2, 16.5}, {49.8, 16.5}, 1, kRed);
  const auto& rgba = canvas.pixels();
  for (int x : {12, 30, 48}) EXPECT_LE(difference(pixel(rgba, 64, x, 16), kRed), 2) << x;
  EXPECT_EQ(difference(pixel(rgba, 64, 30, 14), kWhite), 0);
  EXPECT_EQ(difference(pixel(rgba, 64, 30, 18), kWhite), 0);
  EXPECT_EQ(difference(pixel(rgba, 64, 5, 16), kWhite), 0);
  EXPECT_EQ(difference(pixel(rgba, 64, 55, 16), kWhite), 0);
  const Box box = inked(rgba, 64, 32, kWhite);
  EXPECT_EQ(box.left, 10);
  EXPECT_EQ(box.right, 50);
  EXPECT_GE(box.top, 15);
  EXPECT_LE(box.bottom, 18);
}

TEST(Canvas, ADashedPolylineLeavesGaps) {
  Canvas canvas(64, 16);
  canvas.polyline({{0, 8.5}, {64, 8.5}}, 1, kBlue, 8);
  const auto& rgba = canvas.pixels();
  int on = 0, off = 0;
  for (int x = 0; x < 64; ++x) (difference(pixel(rgba, 64, x, 8), kWhite) > 100 ? on : off)++;
  EXPECT_GT(on, 20);
  EXPECT_GT(off, 20);
}

TEST(Canvas, MarkersAreFilledHollowOrRings) {
  Canvas canvas(90, 30);
  canvas.rect({60, 0}, {90, 30}, kBlue);
  canvas.marker(Marker::kCircle, {15, 15}, 16, kRed);
  canvas.marker(Marker::kSquare, {45, 15}, 16, kRed, true);
  canvas.marker(Marker::kRing, {75, 15}, 16, kRed);
  const auto& rgba = canvas.pixels();
  EXPECT_LE(difference(pixel(rgba, 90, 15, 15), kRed), 2);    // filled
  EXPECT_EQ(difference(pixel(rgba, 90, 45, 15), kWhite), 0);  // hollow: white inside
  EXPECT_LE(difference(pixel(rgba, 90, 75, 15), kBlue), 2);   // a ring keeps what is under it
  // Every outline reaches its size: red pixels 7 px from the centre, none 10 px away.
  for (int cx : {15, 45, 75}) {
    EXPECT_LE(difference(pixel(rgba, 90, cx + 7, 15), kRed), 60) << cx;
    EXPECT_GT(difference(pixel(rgba, 90, cx, 15 - 10), kRed), 60) << cx;
  }
}

TEST(Canvas, EveryMarkerShapeIsCentredOnItsPoint) {
  for (Marker m : {Marker::kCircle, Marker::kSquare, Marker::kTriangle, Marker::kTriangleDown,
                   Marker::kDiamond, Marker::kStar, Marker::kHexagon}) {
    Canvas canvas(40, 40);
    canvas.marker(m, {20, 20}, 14, kBlack);
    const auto& rgba = canvas.pixels();
    EXPECT_LE(difference(pixel(rgba, 40, 20, 20), kBlack), 2) << static_cast<int>(m);
    const Box box = inked(rgba, 40, 40, kWhite);
    EXPECT_NEAR(0.5 * (box.left + box.right), 20, 1.5) << static_cast<int>(m);
    EXPECT_NEAR(0.5 * (box.top + box.bottom), 20, 2.5) << static_cast<int>(m);
    EXPECT_GE(box.right - box.left, 11) << static_cast<int>(m);
    EXPECT_LE(box.right - box.left, 21) << static_cast<int>(m);
  }
}

TEST(Canvas, TextInksInsideItsBoxAndSpansItsMeasure) {
  for (Align align : {Align::kLeft, Align::kCenter, Align::kRight}) {
    Canvas canvas(600, 60);
    const std::string text = "Shields number \u03b8 = 10\u207b\u00b3";
    canvas.text(text, {300, 40}, 20, kBlack, align);
    const Box box = canvas.text_box(text, {300, 40}, 20, align);
    const double width = canvas.measure(text, 20);
    EXPECT_DOUBLE_EQ(box.right - box.left, width);
    const TextMetrics m = canvas.metrics(20);
    EXPECT_EQ(box.top, 40 - m.ascent);
    EXPECT_EQ(box.bottom, 40 + m.descent);
    const double anchor = align == Align::kLeft    ? box.left
                          : align == Align::kRight ? box.right
                                                   : 0.5 * (box.left + box.right);
    EXPECT_NEAR(anchor, 300, 1);
    const Box ink = inked(canvas.pixels(), 600, 60, kWhite);
    EXPECT_GE(ink.left, box.left - 1);
    EXPECT_LE(ink.right, box.right + 1);
    EXPECT_GE(ink.top, box.top);
    EXPECT_LE(ink.bottom, box.bottom);
    EXPECT_GT(ink.right - ink.left, 0.9 * width);  // the side bearings are the rest
  }
}

TEST(Canvas, DrawsInTheOrderGiven) {
  // Text, then a rectangle over it: the rectangle hides it; the other way round, it shows.
  for (const bool text_first : {true, false}) {
    Canvas canvas(120, 40);
    const Box box = canvas.text_box("Wind", {20, 28}, 20);
    auto cover = [&] { canvas.rect({box.left, box.top}, {box.right, box.bottom}, kBlue); };
    if (!text_first) cover();
    canvas.text("Wind", {20, 28}, 20, kWhite);
    if (text_first) cover();
    // Outside the blue box the canvas is white too: look inside it only.
    bool text_shows = false;
    const auto& rgba = canvas.pixels();
    for (int y = int(box.top); y < int(box.bottom); ++y)
      for (int x = int(box.left); x < int(box.right); ++x)
        text_shows = text_shows || difference(pixel(rgba, 120, x, y), kWhite) < 30;
    EXPECT_EQ(text_shows, !text_first);
  }
}

TEST(Canvas, ThePngHoldsThePixels) {
  testing::ScratchDir dir("canvas_png");
  Canvas canvas(40, 30, {250, 250, 240, 255});
  canvas.line({0, 0}, {40, 30}, 3, kRed);
  canvas.marker(Marker::kStar, {28, 10}, 12, kBlue);
  canvas.text("q", {5, 25}, 14, kBlack);
  const std::string path = (dir.path() / "canvas.png").string();
  canvas.write_png(path);
  const Image image = read_png(path);
  ASSERT_EQ(image.width, 40);
  ASSERT_EQ(image.height, 30);
  const auto& drawn = canvas.pixels();
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x)
      ASSERT_EQ(difference(pixel(image.rgba, 40, x, y), pixel(drawn, 40, x, y)), 0)
          << x << "," << y;
  EXPECT_THROW(canvas.write_png((dir.path() / "no" / "such" / "dir.png").string()),
               std::runtime_error);
}

TEST(Canvas, TwoCanvasesDrawIndependently) {
  Canvas a(16, 16), b(16, 16);
  a.rect({0, 0}, {16, 16}, kRed);
  b.rect({0, 0}, {8, 16}, kBlue);
  EXPECT_LE(difference(pixel(a.pixels(), 16, 12, 8), kRed), 2);
  EXPECT_EQ(difference(pixel(b.pixels(), 16, 12, 8), kWhite), 0);
  EXPECT_LE(difference(pixel(b.pixels(), 16, 4, 8), kBlue), 2);
}

}  // namespace
}  // namespace saltation::render
