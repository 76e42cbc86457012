// PNG files: libpng straight from the RGBA frame buffer (row pointers, the filler byte skipped),
// at compression level 1 with no filter: measured 4x faster than the defaults here and no larger
// for these flat images.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace saltation::render {

/// Writes RGBA pixels (top row first) as an 8-bit RGB PNG; throws std::runtime_error on failure.
void write_png(const std::string& path, const std::uint8_t* rgba, int width, int height);
inline void write_png(const std::string& path, const std::vector<std::uint8_t>& rgba, int width,
                      int height) {
  write_png(path, rgba.data(), width, height);
}

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // top row first; alpha 255 where the file has none
};

/// Reads any PNG as 8-bit RGBA; throws std::runtime_error on failure.
Image read_png(const std::string& path);

}  // namespace saltation::render
