// The contact sheet: thumbnails are box-filtered frames, the samples span the whole run however
// long it gets, and adds out of order and from several threads (the PNG encoders make them)
// give the sheet in-order adds give.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "render/contact_sheet.h"
#include "render/png_io.h"
#include "render_test_support.h"

namespace saltation::render {
namespace {

using testing::ScratchDir;

constexpr int kGap = 4;  // px between thumbnails, as contact_sheet.cpp draws them

/// A flat frame whose red channel is the frame's number, so each thumbnail says which it is.
std::vector<std::uint8_t> numbered_frame(int width, int height, long n) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4, 255);
  for (std::size_t i = 0; i < rgba.size(); i += 4) rgba[i] = static_cast<std::uint8_t>(n);
  return rgba;
}

/// The frame numbers of the thumbnails on a sheet of 1 x 1 px frames, in sheet order.
std::vector<int> frames_on_sheet(const std::string& path, int columns) {
  const Image sheet = read_png(path);
  std::vector<int> frames;
  for (int row = 0;; ++row) {
    const int y = kGap + row * (1 + kGap);
    if (y >= sheet.height) break;
    for (int column = 0; column < columns; ++column) {
      const int x = kGap + column * (1 + kGap);
      const std::uint8_t* p = &sheet.rgba[(static_cast<std::size_t>(y) * sheet.width + x) * 4];
      if (p[1] == 255) frames.push_back(p[0]);  // green 255: a frame; 200: the grey gap
    }
  }
  return frames;
}

TEST(ContactSheet, ThumbnailIsTheRoundedBoxAverageOfTheFrame) {
  // Frames 480 f px wide shrink by f (thumbnails about 480 px wide): each thumbnail pixel is the
  // mean of an f x f block, rounded half up. Pixel (x, y) of a block holds v = x % f + f (y % f)
  // in red and 255 - v in green: the block's v run through 0 ... f^2 - 1, so red averages to
  // (f^2 - 1) / 2 (1.5 -> 2 for f = 2, 4 for f = 3, 112 for f = 15, a 7200 px frame) and green
  // to 255 minus that (253.5 -> 254).
  for (const int f : {2, 3, 15}) {
    SCOPED_TRACE("factor " + std::to_string(f));
    const int width = 480 * f, height = f;
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4, 77);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
        p[0] = static_cast<std::uint8_t>(x % f + f * (y % f));
        p[1] = static_cast<std::uint8_t>(255 - p[0]);
      }
    ContactSheet sheet(width, height);
    ASSERT_EQ(sheet.thumbnail_width(), 480);
    ASSERT_EQ(sheet.thumbnail_height(), 1);
    sheet.add(0, rgba.data());
    ScratchDir out("contact_sheet_box");
    const std::string path = (out.path() / "sheet.png").string();
    sheet.write(path);
    const Image image = read_png(path);
    ASSERT_EQ(image.width, 480 + 2 * kGap);
    ASSERT_EQ(image.height, 1 + 2 * kGap);
    const int twice_mean = f * f - 1;
    for (int tx : {0, 1, 239, 479}) {
      const std::uint8_t* p =
          &image.rgba[(static_cast<std::size_t>(kGap) * image.width + kGap + tx) * 4];
      EXPECT_EQ(p[0], (twice_mean + 1) / 2);
      EXPECT_EQ(p[1], (2 * 255 - twice_mean + 1) / 2);
      EXPECT_EQ(p[2], 77);
    }
  }
}

TEST(ContactSheet, SamplesSpanTheRunFromFirstFrameToNearlyTheLast) {
  // 100 frames on a 4 x 4 sheet: it keeps at most 32, so every 4th is kept (0, 4, ..., 96) and
  // 16 of those 25 are shown evenly, the first and the last kept included.
  ContactSheet sheet(1, 1);
  for (long n = 0; n < 100; ++n)
    if (sheet.wants(n)) sheet.add(n, numbered_frame(1, 1, n).data());
  EXPECT_FALSE(sheet.wants(2));
  EXPECT_TRUE(sheet.wants(100));
  ScratchDir out("contact_sheet_span");
  const std::string path = (out.path() / "sheet.png").string();
  sheet.write(path);
  std::vector<int> expected;
  for (int i = 0; i < 16; ++i) expected.push_back(4 * (i * 24 / 15));
  EXPECT_EQ(frames_on_sheet(path, 4), expected);
}

TEST(ContactSheet, OutOfOrderAddsGiveTheInOrderSheet) {
  ScratchDir out("contact_sheet_order");
  constexpr long kFrames = 150;
  ContactSheet in_order(1, 1);
  for (long n = 0; n < kFrames; ++n)
    if (in_order.wants(n)) in_order.add(n, numbered_frame(1, 1, n).data());
  const std::string expected = (out.path() / "in_order.png").string();
  in_order.write(expected);

  // Held back: frame 0 (always kept) comes last, frame 33 (dropped long before) next to last.
  ContactSheet late(1, 1);
  std::vector<long> order;
  for (long n = 1; n < kFrames; ++n)
    if (n != 33) order.push_back(n);
  order.push_back(33);
  order.push_back(0);
  for (long n : order) late.add(n, numbered_frame(1, 1, n).data());
  const std::string path = (out.path() / "late.png").string();
  late.write(path);
  EXPECT_EQ(frames_on_sheet(path, 4), frames_on_sheet(expected, 4));

  // Three encoder threads, handed the frames the sheet wanted when each was drawn.
  ContactSheet threaded(1, 1);
  std::mutex mutex;
  std::deque<long> queue;
  for (long n = 0; n < kFrames; ++n) queue.push_back(n);
  std::vector<std::thread> encoders;
  for (int t = 0; t < 3; ++t)
    encoders.emplace_back([&] {
      for (;;) {
        long n;
        {
          std::lock_guard lock(mutex);
          if (queue.empty()) return;
          n = queue.front();
          queue.pop_front();
          if (!threaded.wants(n)) continue;
        }
        threaded.add(n, numbered_frame(1, 1, n).data());
      }
    });
  for (std::thread& encoder : encoders) encoder.join();
  const std::string threaded_path = (out.path() / "threaded.png").string();
  threaded.write(threaded_path);
  EXPECT_EQ(frames_on_sheet(threaded_path, 4), frames_on_sheet(expected, 4));
}

}  // namespace
}  // namespace saltation::render
