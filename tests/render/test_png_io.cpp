// PNG files round-trip exactly and failures are reported, not crashed on.
#include "render/png_io.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "render_test_support.h"

namespace saltation::render {
namespace {

TEST(Png, RoundTripKeepsEveryRgbValue) {
  testing::ScratchDir dir("png");
  constexpr int kWidth = 37, kHeight = 11;  // odd sizes: no row padding assumptions
  std::vector<std::uint8_t> rgba(kWidth * kHeight * 4);
  for (std::size_t i = 0; i < rgba.size(); ++i)
    rgba[i] = static_cast<std::uint8_t>(i % 4 == 3 ? 255 : (i * 37 + i / 4) % 256);
  const std::string path = (dir.path() / "round_trip.png").string();
  write_png(path, rgba, kWidth, kHeight);
  const Image image = read_png(path);
  EXPECT_EQ(image.width, kWidth);
  EXPECT_EQ(image.height, kHeight);
  EXPECT_EQ(image.rgba, rgba);
}

TEST(Png, MissingOrBrokenFilesThrow) {
  testing::ScratchDir dir("png_errors");
  EXPECT_THROW(read_png((dir.path() / "none.png").string()), std::runtime_error);
  const std::string junk = (dir.path() / "junk.png").string();
  std::FILE* f = std::fopen(junk.c_str(), "wb");
  std::fputs("this is not a png", f);
  std::fclose(f);
  EXPECT_THROW(read_png(junk), std::runtime_error);
  std::vector<std::uint8_t> pixel(4, 0);
  EXPECT_THROW(write_png((dir.path() / "no_such_dir" / "x.png").string(), pixel, 1, 1),
               std::runtime_error);
}

}  // namespace
}  // namespace saltation::render
