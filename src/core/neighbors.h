// Verlet neighbour list built from a cell grid: every pair closer than (d_i + d_j)/2 + skin.
// It is rebuilt when some grain has moved more than skin/2 since the last build, so no contact
// is ever missed. Pairs with a frozen grain are kept apart from mobile-mobile pairs so that the
// contact pass needs no per-pair branch.
//
// The dilute phase (optional, set_dilute_speed): a few saltating grains cross half the skin in
// a few steps and would force the whole dense bed to be rebuilt with them. Grains faster than
// the dilute speed at a build are left out of the Verlet list; their contacts are looked up
// again at every step (refresh): against the grains of the list through the build's cell grid
// (those moved less than skin/2 since, and cells are wider than the largest reach plus the skin),
// and against each other by a sweep along x. Their displacement does not make the list stale;
// the next build sorts them again. The contacts found are exactly those of a full list; only the
// order of the pairs, hence the round-off of the force sums, changes.
#pragma once

#include <cstdint>
#include <limits>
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
  /// Grains faster than `speed` (m/s) at a build join the dilute phase; infinite: none (the
  /// default, a plain Verlet list).
  void set_dilute_speed(double speed) { dilute_speed2_ = speed * speed; }
  /// The dilute grains' pairs at the current positions (after every move that did not make the
  /// list stale; rebuild does it too). Nothing to do without dilute grains.
  void refresh(const Grains& g) {
    if (!dilute_.empty()) find_dilute_pairs(g);
  }
  std::size_t dilute_grains() const { return dilute_.size(); }
  /// Records a step's displacement of mobile grain i.
  void moved(std::size_t i, double dx, double dy) { far_ |= record(i, dx, dy); }
  /// Records the step's displacements (sx[i], sy[i]) of grains [n0, n): one branch-free sweep
  /// (it vectorizes), for the position update.
  void moved(std::size_t n0, std::size_t n, const double* sx, const double* sy);
  /// True when a grain has moved far enough that a contact could be missed.
  bool stale() const { return far_; }

  const std::vector<Pair>& mobile_pairs() const { return mobile_; }  // both grains mobile
  const std::vector<Pair>& fixed_pairs() const { return fixed_; }    // i frozen, j mobile
  long builds() const { return builds_; }
  double skin() const { return skin_; }

  /// The evolving state, for a checkpoint (state_io.h): load() into an object built from the
  /// same model restores it exactly.
  void save(StateWriter& out) const;
  void load(StateReader& in);

 private:
  template <class Self, class Archive>
  static void transfer(Self& self, Archive& ar);
  void find_dilute_pairs(const Grains& g);
  // Adds (dx, dy) to grain i's displacement since the build; true if it is now beyond skin/2 or
  // not a number (!(d2 <= ...) is true for NaN). Dilute grains (keep_ = 0) never are, unless NaN.
  bool record(std::size_t i, double dx, double dy) {
    const double ux = disp_x_[i] += dx, uy = disp_y_[i] += dy;
    return !((ux * ux + uy * uy) * keep_[i] <= 0.25 * skin_ * skin_);
  }

  double width_, height_, skin_;
  std::vector<Pair> mobile_, fixed_;
  std::vector<double> disp_x_, disp_y_;
  // Dilute phase: its grains, 1 for a grain of the list and 0 for a dilute one (a NaN
  // displacement times 0 stays NaN), and the lengths of the lists' dense parts.
  double dilute_speed2_ = std::numeric_limits<double>::infinity();
  std::vector<std::uint32_t> dilute_, by_x_;
  std::vector<double> keep_;
  std::size_t dense_mobile_ = 0, dense_fixed_ = 0;
  int nx_ = 1, ny_ = 1;
  double cw_ = 1, ch_ = 1, y_lo_ = 0;
  bool far_ = false;  // some grain is beyond skin/2 (or NaN) since the build
  long builds_ = 0;
  // Cell grid of the list's grains (counting sort into cells).
  std::vector<std::uint32_t> cell_start_, cell_items_, grain_cell_;
};

/// Minimum-image x separation in a periodic box of length L (|dx| <= L/2 on return).
inline double periodic_dx(double dx, double L) {
  if (dx > 0.5 * L) return dx - L;
  if (dx < -0.5 * L) return dx + L;
  return dx;
}

}  // namespace saltation
