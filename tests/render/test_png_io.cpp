// PNG files round-trip exactly and failures are reported, not crashed on. The writer is checked
// against two independent decoders: libpng (read_png, which checks every chunk's CRC) and zlib's
// inflate on the IDAT stream (which checks the Adler-32), and its sizes against zlib level 1,
// the old writer's compressor.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/png_io.h"
#include "render/renderer.h"
#include "render_test_support.h"

namespace saltation::render {
namespace {

using testing::Lcg;

struct Picture {
  int width, height;
  std::vector<std::uint8_t> rgba;
};

Picture filled(int width, int height, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  Picture image{width, height,
                std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height * 4)};
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    image.rgba[i] = r, image.rgba[i + 1] = g, image.rgba[i + 2] = b, image.rgba[i + 3] = 255;
  }
  return image;
}

Picture noise(int width, int height, std::uint32_t seed) {
  Picture image = filled(width, height, 0, 0, 0);
  Lcg lcg(seed);
  for (auto& byte : image.rgba) byte = static_cast<std::uint8_t>(256 * lcg.uniform());
  return image;
}

/// What a frame looks like, drawn here without GL: a vertical colour gradient, a band whose
/// colour changes along x (each row the one above), flat disks with antialiased edges and thin
/// antialiased lines.
Picture disks_and_gradients(int width, int height, int disks) {
  Picture image = filled(width, height, 0, 0, 0);
  const auto blend = [&](int x, int y, double coverage, double r, double g, double b) {
    std::uint8_t* p = image.rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4;
    const double c = std::clamp(coverage, 0.0, 1.0);
    p[0] = static_cast<std::uint8_t>(std::lround(p[0] * (1 - c) + r * c));
    p[1] = static_cast<std::uint8_t>(std::lround(p[1] * (1 - c) + g * c));
    p[2] = static_cast<std::uint8_t>(std::lround(p[2] * (1 - c) + b * c));
  };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double band = y > height / 4 && y < height / 3 ? 1.0 : 0.0;
      blend(x, y, 1, 250 - 0.1 * y, 250 - 0.05 * y, 255 - band * 200.0 * x / width);
    }
  Lcg lcg(7);
  for (int i = 0; i < disks; ++i) {
    const double cx = width * lcg.uniform(), cy = height * (0.5 + 0.5 * lcg.uniform());
    const double radius = 2 + 8 * lcg.uniform(), shade = 255 * lcg.uniform();
    for (int y = std::max(0, static_cast<int>(cy - radius - 1));
         y <= std::min(height - 1, static_cast<int>(cy + radius + 1)); ++y)
      for (int x = std::max(0, static_cast<int>(cx - radius - 1));
           x <= std::min(width - 1, static_cast<int>(cx + radius + 1)); ++x)
        blend(x, y, radius + 0.5 - std::hypot(x - cx, y - cy), 60, shade, 120);
  }
  for (int x = 0; x < width; ++x) {
    const double y = height * (0.2 + 0.1 * std::sin(x * 0.01));
    for (int dy = -1; dy <= 1; ++dy) {
      const int row = static_cast<int>(y) + dy;
      if (row >= 0 && row < height) blend(x, row, 1 - std::abs(row - y), 200, 30, 90);
    }
  }
  return image;
}

/// The image data as the PNG stream holds it unfiltered: a filter byte 0, then RGB, per row.
std::vector<std::uint8_t> rows_of(const Picture& image) {
  std::vector<std::uint8_t> rows;
  for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
    if (i % (static_cast<std::size_t>(image.width) * 4) == 0) rows.push_back(0);
    rows.insert(rows.end(), image.rgba.begin() + i, image.rgba.begin() + i + 3);
  }
  return rows;
}

/// The file's size, and zlib level 1 of the same rows as a PNG file (57 bytes of chunks): what
/// the old libpng writer made.
std::size_t zlib_level1_size(const Picture& image) {
  const std::vector<std::uint8_t> rows = rows_of(image);
  uLongf size = compressBound(static_cast<uLong>(rows.size()));
  std::vector<Bytef> out(size);
  EXPECT_EQ(compress2(out.data(), &size, rows.data(), static_cast<uLong>(rows.size()), 1), Z_OK);
  return size + 57;
}

class PngFile {
 public:
  PngFile(const testing::ScratchDir& dir, const Picture& image, const std::string& name)
      : path_((dir.path() / name).string()) {
    write_png(path_, image.rgba, image.width, image.height);
  }
  const std::string& path() const { return path_; }
  std::size_t size() const { return std::filesystem::file_size(path_); }

  /// Decoded by libpng: the RGB must be the written one, alpha 255.
  void expect_decodes_to(const Picture& image) const {
    const Image decoded = read_png(path_);
    ASSERT_EQ(decoded.width, image.width);
    ASSERT_EQ(decoded.height, image.height);
    std::vector<std::uint8_t> expected = image.rgba;
    for (std::size_t i = 3; i < expected.size(); i += 4) expected[i] = 255;
    EXPECT_TRUE(decoded.rgba == expected) << "pixels differ in " << path_;
  }

  /// Taken apart by hand: the chunks in order with their CRCs, and the IDAT data inflated by
  /// zlib (Adler-32 checked) to exactly the rows.
  void expect_stream_of(const Picture& image) const {
    std::ifstream in(path_, std::ios::binary);
    const std::vector<std::uint8_t> file{std::istreambuf_iterator<char>(in), {}};
    const auto be32 = [&](std::size_t at) {
      return std::uint32_t{file[at]} << 24 | std::uint32_t{file[at + 1]} << 16 |
             std::uint32_t{file[at + 2]} << 8 | file[at + 3];
    };
    const std::vector<std::uint8_t> signature = {137, 80, 78, 71, 13, 10, 26, 10};
    ASSERT_GE(file.size(), 8u);
    EXPECT_TRUE(std::equal(signature.begin(), signature.end(), file.begin()));
    std::vector<std::string> types;
    std::vector<std::uint8_t> idat;
    for (std::size_t at = 8; at + 12 <= file.size();) {
      const std::uint32_t length = be32(at);
      ASSERT_LE(at + 12 + length, file.size());
      const std::string type(file.begin() + at + 4, file.begin() + at + 8);
      types.push_back(type);
      EXPECT_EQ(crc32(0, file.data() + at + 4, length + 4), be32(at + 8 + length)) << type;
      if (type == "IHDR") {
        EXPECT_EQ(be32(at + 8), static_cast<std::uint32_t>(image.width));
        EXPECT_EQ(be32(at + 12), static_cast<std::uint32_t>(image.height));
        EXPECT_EQ(std::vector<std::uint8_t>(file.begin() + at + 16, file.begin() + at + 21),
                  (std::vector<std::uint8_t>{8, 2, 0, 0, 0}));  // 8-bit RGB, no interlace
      }
      if (type == "IDAT")
        idat.insert(idat.end(), file.begin() + at + 8, file.begin() + at + 8 + length);
      at += 12 + length;
    }
    EXPECT_EQ(types.front(), "IHDR");
    EXPECT_EQ(types.back(), "IEND");
    const std::vector<std::uint8_t> rows = rows_of(image);
    std::vector<std::uint8_t> inflated(rows.size() + 1);  // one spare: a longer stream shows
    uLongf size = static_cast<uLongf>(inflated.size());
    ASSERT_EQ(uncompress(inflated.data(), &size, idat.data(), static_cast<uLong>(idat.size())),
              Z_OK);
    inflated.resize(size);
    EXPECT_TRUE(inflated == rows) << "the stream is not the rows of " << path_;
  }

 private:
  std::string path_;
};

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

// The frames `serve` sends are encoded in memory: the same bytes as the file.
TEST(Png, EncodedInMemoryIsTheFileByteForByte) {
  testing::ScratchDir dir("png_memory");
  constexpr int kWidth = 53, kHeight = 17;
  std::vector<std::uint8_t> rgba(kWidth * kHeight * 4);
  for (std::size_t i = 0; i < rgba.size(); ++i)
    rgba[i] = static_cast<std::uint8_t>(i % 4 == 3 ? 255 : (i / 40) % 7 * 30);
  const std::string path = (dir.path() / "file.png").string();
  write_png(path, rgba, kWidth, kHeight);
  std::ifstream in(path, std::ios::binary);
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(encode_png(rgba.data(), kWidth, kHeight), file);
  EXPECT_THROW(encode_png(rgba.data(), 0, kHeight), std::runtime_error);
}

// A flat frame is runs alone: a row is its filter byte and 23 runs of at most 86 pixels
// (deflate's 258 bytes), each a few bits in a block's code of a handful of symbols, the one from
// the row above 11 bits more for its distance: under 16 bytes a row, and under zlib level 1.
TEST(Png, FlatFrameIsRunsAlone) {
  testing::ScratchDir dir("png_flat");
  const Picture image = filled(1920, 576, 255, 255, 255);
  const PngFile png(dir, image, "flat.png");
  png.expect_decodes_to(image);
  png.expect_stream_of(image);
  EXPECT_LT(png.size(), 576u * 16);
  EXPECT_LE(png.size(), zlib_level1_size(image));
}

// Noise has no runs and a flat histogram, so it goes stored: its rows and 5 bytes per stored
// block of up to 65535 bytes, 0.008 %, and the chunks (57 bytes). Huffman codes, 8 bits a byte
// and a header of ~100 bytes per block, would not fit in 0.01 % and 100 bytes more.
TEST(Png, NoiseIsStored) {
  testing::ScratchDir dir("png_noise");
  const Picture image = noise(640, 480, 3);
  const PngFile png(dir, image, "noise.png");
  png.expect_decodes_to(image);
  png.expect_stream_of(image);
  const std::size_t rows = rows_of(image).size();
  EXPECT_LE(png.size(), rows + rows / 10000 + 100);
}

// Disks, gradients and antialiased lines, as in a frame: exact, and at most 1.5 times zlib level 1.
TEST(Png, DisksAndGradientsRoundTripWithinOneAndAHalfZlib) {
  testing::ScratchDir dir("png_disks");
  const Picture image = disks_and_gradients(1920, 576, 2000);
  const PngFile png(dir, image, "disks.png");
  png.expect_decodes_to(image);
  png.expect_stream_of(image);
  EXPECT_LE(png.size(), 1.5 * static_cast<double>(zlib_level1_size(image)));
}

// Sizes at the edges: a single pixel, single rows and columns, widths around one run (86
// pixels) and one deflate match (258 bytes), odd widths; each image part flat, part noise.
TEST(Png, EdgeSizesRoundTrip) {
  testing::ScratchDir dir("png_sizes");
  for (int width : {1, 2, 3, 5, 85, 86, 87, 172, 173, 1001})
    for (int height : {1, 2, 3, 7}) {
      Picture image = noise(width, height, static_cast<std::uint32_t>(width * 31 + height));
      for (std::size_t i = 0; i < image.rgba.size() / 2; ++i) image.rgba[i] = 200;
      const PngFile png(dir, image, std::to_string(width) + "x" + std::to_string(height) + ".png");
      png.expect_decodes_to(image);
      png.expect_stream_of(image);
    }
}

// Rows longer than deflate's 32 KiB window: the row above is out of reach, runs come from the
// pixel before only.
TEST(Png, RowsLongerThanTheWindowRoundTrip) {
  testing::ScratchDir dir("png_wide");
  Picture image = disks_and_gradients(11000, 4, 0);
  const PngFile png(dir, image, "wide.png");
  png.expect_decodes_to(image);
  png.expect_stream_of(image);
}

// A tall image in many blocks, bands of noise (stored) between flat and drawn bands (Huffman
// coded): the blocks join up, the runs from the row above reach across block boundaries.
TEST(Png, StoredAndCodedBlocksJoinUp) {
  testing::ScratchDir dir("png_blocks");
  Picture image = disks_and_gradients(300, 4000, 300);
  const Picture band = noise(300, 700, 11);
  for (int from : {500, 2500})
    std::copy(band.rgba.begin(), band.rgba.end(),
              image.rgba.begin() + static_cast<std::ptrdiff_t>(from) * 300 * 4);
  const PngFile png(dir, image, "blocks.png");
  png.expect_decodes_to(image);
  png.expect_stream_of(image);
}

// Alpha is not written, so it does not break runs either: a flat image with noisy alpha is as
// small as a flat one.
TEST(Png, AlphaIsIgnored) {
  testing::ScratchDir dir("png_alpha");
  const Picture flat = filled(500, 300, 30, 60, 90);
  Picture mottled = flat;
  Lcg lcg(5);
  for (std::size_t i = 3; i < mottled.rgba.size(); i += 4)
    mottled.rgba[i] = static_cast<std::uint8_t>(256 * lcg.uniform());
  const PngFile a(dir, flat, "flat.png"), b(dir, mottled, "mottled.png");
  b.expect_decodes_to(mottled);
  EXPECT_EQ(a.size(), b.size());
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
  EXPECT_THROW(write_png((dir.path() / "empty.png").string(), pixel, 0, 1), std::runtime_error);
}

// A full disk: the error names the file and the cause, and no half-written file stays (here a
// link to /dev/full, which takes any open and fails every write).
// The disk refusing bytes (a 4 kB file-size limit, as `ulimit -f` sets, for a 12 kB frame of
// noise): an error that names the file, and no frame, whole or torn, nor any temporary.
TEST(Png, FailedWriteLeavesNoFile) {
  testing::ScratchDir dir("png_full");
  const std::filesystem::path path = dir.path() / "frame.png";
  const Picture image = noise(64, 64, 1);
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
  rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_png(path.string(), image.rgba, image.width, image.height);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, previous);
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("File too large"), std::string::npos) << message;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

// A frame as the renderer draws it, every overlay, 1920 x 576: exact, within 1.5 zlib level 1.
TEST(PngOfFrame, RenderedFrameRoundTripsWithinOneAndAHalfZlib) {
  RenderSection render;
  render.enabled = true;
  render.width = 1920;
  render.height = 576;
  render.overlays = {"wind", "concentration", "momentum", "h0"};
  Renderer renderer(render);
  const std::vector<std::uint8_t>& frame = renderer.draw(testing::saltation_snapshot(500));
  const Picture image{renderer.width(), renderer.height(), frame};
  testing::ScratchDir dir("png_frame");
  const PngFile png(dir, image, "frame.png");
  png.expect_decodes_to(image);
  png.expect_stream_of(image);
  EXPECT_LE(png.size(), 1.5 * static_cast<double>(zlib_level1_size(image)));
}

}  // namespace
}  // namespace saltation::render
