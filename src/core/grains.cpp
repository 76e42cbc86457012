#include "core/grains.h"

#include <cmath>
#include <stdexcept>

namespace saltation {

void Grains::add(double x_, double y_, double vx_, double vy_, double d_, double density,
                 bool fixed) {
  if (fixed && n_fixed != size()) {
    throw std::logic_error("Grains::add: fixed grains must precede mobile ones");
  }
  x.push_back(x_);
  y.push_back(y_);
  vx.push_back(fixed ? 0.0 : vx_);
  vy.push_back(fixed ? 0.0 : vy_);
  ax.push_back(0.0);
  ay.push_back(0.0);
  ax_old.push_back(0.0);
  ay_old.push_back(0.0);
  d.push_back(d_);
  m.push_back(density * M_PI * d_ * d_ * d_ / 6.0);
  if (fixed) ++n_fixed;
}

namespace {
template <class Self, class Archive>
void transfer(Self& g, Archive& ar) {
  ar(g.n_fixed, g.x, g.y, g.vx, g.vy, g.ax, g.ay, g.ax_old, g.ay_old, g.d, g.m);
}
}  // namespace

void Grains::save(StateWriter& out) const {
  transfer(*this, out);
}
void Grains::load(StateReader& in) {
  transfer(*this, in);
}

}  // namespace saltation
