#include "core/neighbors.h"

#include <algorithm>
#include <cmath>

namespace saltation {

NeighborList::NeighborList(double width, double height, double skin)
    : width_(width), height_(height), skin_(skin) {}

void NeighborList::rebuild(const Grains& g) {
  const std::size_t n = g.size();
  mobile_.clear();
  fixed_.clear();
  disp_x_.assign(n, 0.0);
  disp_y_.assign(n, 0.0);
  max_disp2_ = 0;
  ++builds_;
  if (n == 0) return;

  // Cells at least as wide as the largest interaction range, so neighbours are in the 3x3 block.
  const double d_max = *std::max_element(g.d.begin(), g.d.end());
  const double range = d_max + skin_;
  int nx = std::max(1, static_cast<int>(width_ / range));
  if (nx < 3) nx = 1;  // with fewer than 3 columns the stencil would visit a column twice
  double y_lo = 0, y_hi = height_;
  for (std::size_t i = 0; i < n; ++i) {  // grains may stray outside before a guard stops the run
    y_lo = std::min(y_lo, g.y[i]);
    y_hi = std::max(y_hi, g.y[i]);
  }
  const int ny = std::max(1, static_cast<int>((y_hi - y_lo) / range));
  const double cw = width_ / nx, ch = (y_hi - y_lo) / ny;
  const std::size_t ncell = static_cast<std::size_t>(nx) * ny;

  // Counting sort of grains into cells.
  grain_cell_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    int cx = std::clamp(static_cast<int>(g.x[i] / cw), 0, nx - 1);
    int cy = std::clamp(static_cast<int>((g.y[i] - y_lo) / ch), 0, ny - 1);
    grain_cell_[i] = static_cast<std::uint32_t>(cy * nx + cx);
    ++cell_start_[grain_cell_[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n);
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_items_[fill_[grain_cell_[i]]++] = static_cast<std::uint32_t>(i);

  // Half stencil: each cell meets itself and four of its neighbours, so each pair is seen once.
  static constexpr int kHalf[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  const double skin = skin_;
  auto try_pair = [&](std::uint32_t a, std::uint32_t b) {
    if (a > b) std::swap(a, b);
    if (g.is_fixed(b)) return;  // a < b and b fixed: both frozen, they never interact
    const double dx = periodic_dx(g.x[b] - g.x[a], width_);
    const double dy = g.y[b] - g.y[a];
    const double reach = 0.5 * (g.d[a] + g.d[b]) + skin;
    if (dx * dx + dy * dy < reach * reach) (g.is_fixed(a) ? fixed_ : mobile_).push_back({a, b});
  };
  // Walk the grains in index order (the contact pass then reads memory nearly in order).
  for (std::size_t i = 0; i < n; ++i) {
    const auto a = static_cast<std::uint32_t>(i);
    const std::size_t c = grain_cell_[i];
    const int cx = static_cast<int>(c % nx), cy = static_cast<int>(c / nx);
    for (std::uint32_t q = cell_start_[c]; q < cell_start_[c + 1]; ++q)
      if (cell_items_[q] > a) try_pair(a, cell_items_[q]);
    for (const auto& o : kHalf) {
      if (nx == 1 && o[0] != 0) continue;  // one column: x neighbours are the cell itself
      const int yy = cy + o[1];
      if (yy >= ny) continue;
      const std::size_t e = static_cast<std::size_t>(yy) * nx + (cx + o[0] + nx) % nx;
      for (std::uint32_t q = cell_start_[e]; q < cell_start_[e + 1]; ++q) try_pair(a, cell_items_[q]);
    }
  }
}

}  // namespace saltation
