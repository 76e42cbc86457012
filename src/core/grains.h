// Grain state as arrays per field (structure of arrays). Frozen floor grains come first, in
// [0, n_fixed); mobile grains follow. A grain's index never changes, so it is its id.
#pragma once

#include <cstddef>
#include <vector>

#include "core/state_io.h"

namespace saltation {

struct Grains {
  std::size_t n_fixed = 0;             // grains [0, n_fixed) never move (the rough floor)
  std::vector<double> x, y;            // m, centre (x wrapped into [0, L_x))
  std::vector<double> vx, vy;          // m/s (during the force pass: the predicted velocity)
  std::vector<double> ax, ay;          // m/s^2, acceleration at the current positions
  std::vector<double> ax_old, ay_old;  // m/s^2, acceleration of the previous step
  std::vector<double> d;               // m, diameter
  std::vector<double> m;               // kg, mass rho_s pi d^3 / 6

  std::size_t size() const { return x.size(); }
  std::size_t mobile() const { return size() - n_fixed; }
  bool is_fixed(std::size_t i) const { return i < n_fixed; }

  /// Appends a grain (fixed grains must all be added before the first mobile one).
  void add(double x_, double y_, double vx_, double vy_, double d_, double density, bool fixed);

  /// The state, for a checkpoint (state_io.h); load() replaces every field.
  void save(StateWriter& out) const;
  void load(StateReader& in);
};

}  // namespace saltation
