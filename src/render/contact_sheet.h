// A grid of thumbnails sampled evenly across a run, for a glance at the whole movie.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace saltation::render {

class ContactSheet {
 public:
  /// Thumbnails of width x height frames, at most columns x rows of them on the sheet.
  ContactSheet(int frame_width, int frame_height, int columns = 4, int rows = 4);

  /// Whether the n-th frame (0, 1, 2, ... in order) is to be sampled: add() it if so.
  bool wants(long n) const { return n % stride_ == 0; }
  /// Keeps a thumbnail of the n-th frame (RGBA, top row first).
  void add(long n, const std::uint8_t* rgba);
  /// Writes the sheet as PNG; does nothing when no frame was added.
  void write(const std::string& path) const;

  int thumbnail_width() const { return thumb_width_; }
  int thumbnail_height() const { return thumb_height_; }

 private:
  struct Thumbnail {
    long n;
    std::vector<std::uint8_t> rgba;
  };
  int frame_width_, frame_height_, columns_, rows_;
  int factor_, thumb_width_, thumb_height_;  // box filter of factor x factor pixels
  long stride_ = 1;                          // sample every stride-th frame
  std::vector<Thumbnail> kept_;
};

}  // namespace saltation::render
