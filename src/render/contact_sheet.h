// A grid of thumbnails sampled evenly across a run, for a glance at the whole movie.
// add() may be called from several threads and out of order (the PNG encoders make the
// thumbnails, off the render thread's critical path): the sheet is the same as from in-order calls.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace saltation::render {

class ContactSheet {
 public:
  /// Thumbnails of width x height frames, at most columns x rows of them on the sheet.
  ContactSheet(int frame_width, int frame_height, int columns = 4, int rows = 4);

  /// Whether the n-th frame (0, 1, 2, ...) is to be sampled: add() it if so. A frame it wants
  /// may still be dropped by add() when later frames have made the sampling sparser.
  bool wants(long n) const { return n % stride_.load(std::memory_order_relaxed) == 0; }
  /// Keeps a thumbnail of the n-th frame (RGBA, top row first), if the sampling still wants it.
  void add(long n, const std::uint8_t* rgba);
  /// Writes the sheet as PNG; does nothing when no frame was added. Call after the last add().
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
  std::atomic<long> stride_ = 1;             // sample every stride-th frame (a power of 2)
  mutable std::mutex mutex_;                 // guards kept_ and changes of stride_
  std::vector<Thumbnail> kept_;              // by n
};

}  // namespace saltation::render
