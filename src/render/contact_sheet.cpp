#include "render/contact_sheet.h"

#include <algorithm>
#include <cmath>

#include "render/png_io.h"

namespace saltation::render {

ContactSheet::ContactSheet(int frame_width, int frame_height, int columns, int rows)
    : frame_width_(frame_width),
      frame_height_(frame_height),
      columns_(std::max(1, columns)),
      rows_(std::max(1, rows)) {
  // Thumbnails about 480 px wide: a 1920 px frame shrinks by 4, small frames stay as they are.
  factor_ = std::max(1, static_cast<int>(std::ceil(frame_width / 480.0)));
  thumb_width_ = std::max(1, frame_width / factor_);
  thumb_height_ = std::max(1, frame_height / factor_);
}

void ContactSheet::add(long n, const std::uint8_t* rgba) {
  if (!wants(n)) return;
  // Box filter: add up `factor` frame rows (a loop the compiler vectorises), then the groups of
  // `factor` pixels along that sum. Locals and raw pointers, which byte stores cannot alias.
  const int factor = factor_, width = thumb_width_, height = thumb_height_;
  const std::size_t frame_row = static_cast<std::size_t>(frame_width_) * 4;
  const std::size_t row_bytes = static_cast<std::size_t>(width) * factor * 4;
  const std::uint32_t area = static_cast<std::uint32_t>(factor * factor);
  // The rounded mean as a multiply and shift: a division per byte cost more than all the sums.
  // Exact while area < 4096 (factor < 64, frames under 30 000 px wide).
  const std::uint64_t reciprocal = ((std::uint64_t{1} << 32) + area - 1) / area;
  Thumbnail thumb{n, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height * 4)};
  std::vector<std::uint32_t> column_sums(row_bytes);
  std::uint32_t* sums = column_sums.data();
  for (int ty = 0; ty < height; ++ty) {
    std::fill(column_sums.begin(), column_sums.end(), 0u);
    for (int dy = 0; dy < factor; ++dy) {
      const std::uint8_t* row = rgba + static_cast<std::size_t>(ty * factor + dy) * frame_row;
      for (std::size_t i = 0; i < row_bytes; ++i) sums[i] += row[i];
    }
    std::uint8_t* out = thumb.rgba.data() + static_cast<std::size_t>(ty) * width * 4;
    const std::uint32_t* pixel = sums;
    for (int tx = 0; tx < width; ++tx, out += 4) {
      std::uint32_t sum[4] = {};  // one pixel's channels: a single vector add per pixel
      for (int dx = 0; dx < factor; ++dx, pixel += 4)
        for (int c = 0; c < 4; ++c) sum[c] += pixel[c];
      for (int c = 0; c < 4; ++c)
        out[c] = static_cast<std::uint8_t>(((sum[c] + area / 2) * reciprocal) >> 32);
    }
  }

  std::lock_guard lock(mutex_);
  if (!wants(n)) return;  // sparser since the thumbnail was begun
  const auto at = std::upper_bound(kept_.begin(), kept_.end(), n,
                                   [](long m, const Thumbnail& t) { return m < t.n; });
  kept_.insert(at, std::move(thumb));
  // Never more than twice the sheet: past that keep every other sample and sample half as
  // often, so the kept ones always span the run so far evenly.
  const std::size_t capacity = 2 * static_cast<std::size_t>(columns_) * rows_;
  if (kept_.size() >= capacity) {
    const long stride = 2 * stride_.load();
    stride_.store(stride);
    std::erase_if(kept_, [&](const Thumbnail& t) { return t.n % stride != 0; });
  }
}

void ContactSheet::write(const std::string& path) const {
  std::lock_guard lock(mutex_);
  if (kept_.empty()) return;
  // Pick up to columns x rows thumbnails evenly from the kept ones, first and last included.
  const std::size_t slots = static_cast<std::size_t>(columns_) * rows_;
  std::vector<const Thumbnail*> chosen;
  if (kept_.size() <= slots) {
    for (const Thumbnail& t : kept_) chosen.push_back(&t);
  } else {
    for (std::size_t i = 0; i < slots; ++i)
      chosen.push_back(&kept_[i * (kept_.size() - 1) / (slots - 1)]);
  }

  constexpr int kGap = 4;  // px of grey between thumbnails
  const int columns = std::min<int>(columns_, static_cast<int>(chosen.size()));
  const int rows = (static_cast<int>(chosen.size()) + columns - 1) / columns;
  const int width = columns * thumb_width_ + (columns + 1) * kGap;
  const int height = rows * thumb_height_ + (rows + 1) * kGap;
  std::vector<std::uint8_t> sheet(static_cast<std::size_t>(width) * height * 4, 200);
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const int x0 = kGap + static_cast<int>(i % columns) * (thumb_width_ + kGap);
    const int y0 = kGap + static_cast<int>(i / columns) * (thumb_height_ + kGap);
    for (int y = 0; y < thumb_height_; ++y)
      std::copy_n(chosen[i]->rgba.begin() + static_cast<std::ptrdiff_t>(y) * thumb_width_ * 4,
                  thumb_width_ * 4,
                  sheet.begin() + (static_cast<std::ptrdiff_t>(y0 + y) * width + x0) * 4);
  }
  write_png(path, sheet, width, height);
}

}  // namespace saltation::render
