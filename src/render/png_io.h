// PNG files. Written by a deflate encoder made for rendered frames, straight from the RGBA buffer
// (runs copied from the pixel before or the row above, literals otherwise, Huffman codes per
// block of rows): about 5x faster than libpng at level 1, files about 1.2x its size. Read by
// libpng, whatever the file holds.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace saltation::render {

/// Writes RGBA pixels (top row first) as an 8-bit RGB PNG; throws std::runtime_error on failure,
/// leaving no file behind.
void write_png(const std::string& path, const std::uint8_t* rgba, int width, int height);
inline void write_png(const std::string& path, const std::vector<std::uint8_t>& rgba, int width,
                      int height) {
  write_png(path, rgba.data(), width, height);
}

/// The bytes write_png would write, in memory (frames sent over the network).
std::string encode_png(const std::uint8_t* rgba, int width, int height);

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // top row first; alpha 255 where the file has none
};

/// Reads any PNG as 8-bit RGBA; throws std::runtime_error on failure.
Image read_png(const std::string& path);

}  // namespace saltation::render
