// Verlet neighbour list built from a cell grid: every pair closer than (d_i + d_j)/2 + skin.
// It is rebuilt when some grain has moved more than skin/2 since the last build, so no contact
// is ever missed. Pairs with a frozen grain are kept apart from mobile-mobile pairs so that the
// contact pass needs no per-pair branch.
#pragma once

#include <cstdint>
#include <vector>

#include "core/grains.h"

namespace saltation {

/// A pair of grain indices, first < second.
struct Pair {
  std::uint32_t i, j;
};

class NeighborList {
 public:
  /// width: periodic length in x (m); height: domain height (m); skin (m).
  NeighborList(double width, double height, double skin);

  /// Builds the pair lists from the current positions and resets the displacement record.
  void rebuild(const Grains& g);
  /// Records a step's displacement of mobile grain i; cheap, called from the position update.
  void moved(std::size_t i, double dx, double dy) {
    double& ux = disp_x_[i];
    double& uy = disp_y_[i];
    ux += dx;
    uy += dy;
    const double d2 = ux * ux + uy * uy;
    if (d2 > max_disp2_ || d2 != d2) max_disp2_ = d2;  // a NaN sticks: stale() then says so
  }
  /// True when a grain has moved far enough that a contact could be missed.
  bool stale() const { return !(max_disp2_ <= 0.25 * skin_ * skin_); }  // NaN counts as stale

  const std::vector<Pair>& mobile_pairs() const { return mobile_; }  // both grains mobile
  const std::vector<Pair>& fixed_pairs() const { return fixed_; }    // i frozen, j mobile
  long builds() const { return builds_; }
  double skin() const { return skin_; }

 private:
  double width_, height_, skin_;
  std::vector<Pair> mobile_, fixed_;
  std::vector<double> disp_x_, disp_y_;
  double max_disp2_ = 0;
  long builds_ = 0;
  // Cell grid scratch (counting sort of grains into cells).
  std::vector<std::uint32_t> cell_start_, cell_items_, grain_cell_, fill_;
};

/// Minimum-image x separation in a periodic box of length L (|dx| <= L/2 on return).
inline double periodic_dx(double dx, double L) {
  if (dx > 0.5 * L) return dx - L;
  if (dx < -0.5 * L) return dx + L;
  return dx;
}

}  // namespace saltation
