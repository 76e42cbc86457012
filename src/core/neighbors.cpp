#include "core/neighbors.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace saltation {

NeighborList::NeighborList(double width, double height, double skin)
    : width_(width), height_(height), skin_(skin) {}

void NeighborList::rebuild(const Grains& g) {
  const std::size_t n = g.size();
  mobile_.clear();
  fixed_.clear();
  disp_x_.assign(n, 0.0);
  disp_y_.assign(n, 0.0);
  far_ = false;
  ++builds_;
  // Which grains are dilute this time (frozen ones never are).
  keep_.assign(n, 1.0);
  dilute_.clear();
  if (dilute_speed2_ < std::numeric_limits<double>::infinity())
    for (std::size_t i = g.n_fixed; i < n; ++i)
      if (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] > dilute_speed2_) {
        keep_[i] = 0.0;
        dilute_.push_back(static_cast<std::uint32_t>(i));
      }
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

  // Counting sort of the list's grains into cells (dilute ones are paired at every step instead):
  // counts, their running sums (cell ends), then each grain in place from the back, which leaves
  // every cell's grains in index order and cell_start_ at the cells' starts.
  grain_cell_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  std::uint32_t listed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep_[i] == 0.0) continue;
    int cx = std::clamp(static_cast<int>(g.x[i] / cw), 0, nx - 1);
    int cy = std::clamp(static_cast<int>((g.y[i] - y_lo) / ch), 0, ny - 1);
    grain_cell_[i] = static_cast<std::uint32_t>(cy * nx + cx);
    ++cell_start_[grain_cell_[i]];
    ++listed;
  }
  for (std::size_t c = 1; c < ncell; ++c) cell_start_[c] += cell_start_[c - 1];
  cell_start_[ncell] = listed;
  cell_items_.resize(listed);
  for (std::size_t i = n; i-- > 0;)
    if (keep_[i] != 0.0) cell_items_[--cell_start_[grain_cell_[i]]] = static_cast<std::uint32_t>(i);

  // Half stencil: each cell meets itself and four of its neighbours, so each pair is seen once.
  // The x image of a neighbour cell is known from its column: a shift of L_x where the stencil
  // wraps around the box, none elsewhere (columns are at least a range wide: a pair that the
  // shift and the minimum image would place differently is out of reach either way). One column:
  // the minimum image.
  static constexpr int kHalf[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  const double skin = skin_, w = width_;
  const bool one_column = nx == 1;
  auto try_pair = [&](std::uint32_t a, std::uint32_t b, double shift) {
    if (g.is_fixed(std::max(a, b))) return;  // both frozen: they never interact
    const double dx_raw = g.x[b] - g.x[a];
    const double dx = one_column ? periodic_dx(dx_raw, w) : dx_raw + shift;
    const double dy = g.y[b] - g.y[a];
    const double reach = 0.5 * (g.d[a] + g.d[b]) + skin;
    if (!(dx * dx + dy * dy < reach * reach)) return;
    if (a > b) std::swap(a, b);
    (g.is_fixed(a) ? fixed_ : mobile_).push_back({a, b});
  };
  // Walk the grains in index order (the contact pass then reads memory nearly in order).
  for (std::size_t i = 0; i < n; ++i) {
    if (keep_[i] == 0.0) continue;
    const auto a = static_cast<std::uint32_t>(i);
    const std::size_t c = grain_cell_[i];
    const int cx = static_cast<int>(c % nx), cy = static_cast<int>(c / nx);
    for (std::uint32_t q = cell_start_[c]; q < cell_start_[c + 1]; ++q)
      if (cell_items_[q] > a) try_pair(a, cell_items_[q], 0.0);
    for (const auto& o : kHalf) {
      if (one_column && o[0] != 0) continue;  // one column: x neighbours are the cell itself
      const int yy = cy + o[1];
      if (yy >= ny) continue;
      const int xx = cx + o[0];
      const bool right = xx >= nx, left = xx < 0;  // around the box
      const double shift = right ? w : left ? -w : 0.0;
      const std::size_t e = static_cast<std::size_t>(yy) * nx + (right ? 0 : left ? nx - 1 : xx);
      for (std::uint32_t q = cell_start_[e]; q < cell_start_[e + 1]; ++q)
        try_pair(a, cell_items_[q], shift);
    }
  }
  nx_ = nx, ny_ = ny, cw_ = cw, ch_ = ch, y_lo_ = y_lo;
  dense_mobile_ = mobile_.size();
  dense_fixed_ = fixed_.size();
  refresh(g);
}

void NeighborList::moved(std::size_t n0, std::size_t n, const double* sx, const double* sy) {
  // record() for each grain, with the members in local pointers so that the loop vectorizes.
  double* __restrict ux = disp_x_.data();
  double* __restrict uy = disp_y_.data();
  const double* __restrict keep = keep_.data();
  const double limit2 = 0.25 * skin_ * skin_;
  int far = 0;
#pragma omp simd reduction(| : far)
  for (std::size_t i = n0; i < n; ++i) {
    ux[i] += sx[i];
    uy[i] += sy[i];
    far |= !((ux[i] * ux[i] + uy[i] * uy[i]) * keep[i] <= limit2);
  }
  far_ |= far != 0;
}

void NeighborList::find_dilute_pairs(const Grains& g) {
  mobile_.resize(dense_mobile_);
  fixed_.resize(dense_fixed_);
  // Pairs within reach + skin, as in the list (a little more than the contacts: the pair passes
  // test the overlap themselves).
  auto add = [&](std::uint32_t a, std::uint32_t b, double dx, double dy) {
    const double reach = 0.5 * (g.d[a] + g.d[b]) + skin_;
    if (dx * dx + dy * dy >= reach * reach) return;
    if (a > b) std::swap(a, b);
    (g.is_fixed(a) ? fixed_ : mobile_).push_back({a, b});
  };
  // Against the grains of the list, through the build's cells (3 x 3 around the grain now).
  for (std::uint32_t a : dilute_) {
    const int cx = std::clamp(static_cast<int>(g.x[a] / cw_), 0, nx_ - 1);
    const int cy = std::clamp(static_cast<int>((g.y[a] - y_lo_) / ch_), 0, ny_ - 1);
    for (int oy = -1; oy <= 1; ++oy) {
      const int yy = cy + oy;
      if (yy < 0 || yy >= ny_) continue;
      for (int ox = -1; ox <= 1; ++ox) {
        if (nx_ == 1 && ox != 0) continue;  // one column: x neighbours are the cell itself
        const std::size_t e = static_cast<std::size_t>(yy) * nx_ + (cx + ox + nx_) % nx_;
        for (std::uint32_t q = cell_start_[e]; q < cell_start_[e + 1]; ++q) {
          const std::uint32_t b = cell_items_[q];  // a grain of the list (dilute ones: below)
          add(a, b, periodic_dx(g.x[b] - g.x[a], width_), g.y[b] - g.y[a]);
        }
      }
    }
  }
  // Among themselves: sorted by x, each meets those ahead of it within the largest reach (and
  // across the periodic boundary).
  double d_max = 0;
  for (std::uint32_t a : dilute_) d_max = std::max(d_max, g.d[a]);
  const double range = d_max + skin_;
  by_x_.assign(dilute_.begin(), dilute_.end());
  std::sort(by_x_.begin(), by_x_.end(), [&](std::uint32_t a, std::uint32_t b) {
    return g.x[a] < g.x[b] || (g.x[a] == g.x[b] && a < b);
  });
  const std::size_t m = by_x_.size();
  if (width_ < 2 * range) {  // a box this narrow: every pair once, by brute force
    for (std::size_t p = 0; p < m; ++p)
      for (std::size_t k = p + 1; k < m; ++k)
        add(by_x_[p], by_x_[k], periodic_dx(g.x[by_x_[k]] - g.x[by_x_[p]], width_),
            g.y[by_x_[k]] - g.y[by_x_[p]]);
    return;
  }
  for (std::size_t p = 0; p < m; ++p) {
    const std::uint32_t a = by_x_[p];
    for (std::size_t k = 1; k < m; ++k) {  // at most once around the box
      const std::uint32_t b = by_x_[(p + k) % m];
      const double ahead = g.x[b] - g.x[a] + (p + k >= m ? width_ : 0.0);
      if (ahead >= range) break;
      add(a, b, periodic_dx(g.x[b] - g.x[a], width_), g.y[b] - g.y[a]);
    }
  }
}

template <class Self, class Archive>
void NeighborList::transfer(Self& self, Archive& ar) {
  ar(self.mobile_, self.fixed_, self.disp_x_, self.disp_y_, self.dilute_speed2_, self.dilute_,
     self.by_x_, self.keep_, self.dense_mobile_, self.dense_fixed_, self.nx_, self.ny_, self.cw_,
     self.ch_, self.y_lo_, self.far_, self.builds_, self.cell_start_, self.cell_items_,
     self.grain_cell_);
}

void NeighborList::save(StateWriter& out) const {
  transfer(*this, out);
}
void NeighborList::load(StateReader& in) {
  transfer(*this, in);
}

}  // namespace saltation
