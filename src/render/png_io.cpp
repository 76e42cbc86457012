#include "render/png_io.h"

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace saltation::render {
namespace {

// libpng reports errors by longjmp. The functions that set the jump point hold only plain data,
// so no destructor is skipped; the message lands here and becomes an exception afterwards.
struct ErrorSink {
  char message[256] = "";
};

void on_error(png_structp png, png_const_charp message) {
  auto* sink = static_cast<ErrorSink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof sink->message, "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

struct File {
  std::FILE* handle;
  ~File() {
    if (handle) std::fclose(handle);
  }
};

bool encode(std::FILE* file, png_bytepp rows, png_uint_32 width, png_uint_32 height,
            ErrorSink* sink) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, sink, on_error, on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(sink->message, sizeof sink->message, "out of memory");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 1);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_write_info(png, info);
  png_set_filler(png, 0, PNG_FILLER_AFTER);  // rows are RGBA in memory, RGB in the file
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

bool decode(std::FILE* file, Image* image, std::vector<png_bytep>* rows, ErrorSink* sink) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, sink, on_error, on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(sink->message, sizeof sink->message, "out of memory");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, file);
  png_read_info(png, info);
  // Whatever the file holds, deliver 8-bit RGBA.
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_gray_to_rgb(png);
  png_set_filler(png, 0xff, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  image->width = static_cast<int>(png_get_image_width(png, info));
  image->height = static_cast<int>(png_get_image_height(png, info));
  image->rgba.assign(static_cast<std::size_t>(image->width) * image->height * 4, 0);
  rows->resize(static_cast<std::size_t>(image->height));
  for (std::size_t y = 0; y < rows->size(); ++y)
    (*rows)[y] = image->rgba.data() + y * static_cast<std::size_t>(image->width) * 4;
  png_read_image(png, rows->data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

void write_png(const std::string& path, const std::uint8_t* rgba, int width, int height) {
  if (width <= 0 || height <= 0) throw std::runtime_error("write_png " + path + ": empty image");
  File file{std::fopen(path.c_str(), "wb")};
  if (!file.handle)
    throw std::runtime_error("write_png: cannot open " + path + ": " + std::strerror(errno));
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (std::size_t y = 0; y < rows.size(); ++y)
    rows[y] = const_cast<png_bytep>(rgba + y * static_cast<std::size_t>(width) * 4);
  ErrorSink sink;
  if (!encode(file.handle, rows.data(), static_cast<png_uint_32>(width),
              static_cast<png_uint_32>(height), &sink))
    throw std::runtime_error("write_png " + path + ": " + sink.message);
  std::FILE* handle = file.handle;
  file.handle = nullptr;
  if (std::fclose(handle) != 0)
    throw std::runtime_error("write_png " + path + ": " + std::strerror(errno));
}

Image read_png(const std::string& path) {
  File file{std::fopen(path.c_str(), "rb")};
  if (!file.handle)
    throw std::runtime_error("read_png: cannot open " + path + ": " + std::strerror(errno));
  Image image;
  std::vector<png_bytep> rows;
  ErrorSink sink;
  if (!decode(file.handle, &image, &rows, &sink))
    throw std::runtime_error("read_png " + path + ": " + sink.message);
  return image;
}

}  // namespace saltation::render
