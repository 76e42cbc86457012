// Synthetic snapshots for the render tests and the render benchmark: a floor of fixed grains, a
// packed bed, grains in flight faster the higher they are, and profiles shaped like the paper's
// (log-law wind above h0, slowed near the bed by the grains; concentration and momentum transfer
// concentrated at the bed). Deterministic: the same arguments give the same snapshot everywhere.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/snapshot.h"

namespace saltation::render::testing {

/// A 32-bit linear congruential generator (Numerical Recipes): the same numbers on every
/// platform, unlike the standard distributions.
class Lcg {
 public:
  explicit Lcg(std::uint32_t seed) : state_(seed) {}
  /// Uniform in [0, 1).
  double uniform() {
    state_ = 1664525u * state_ + 1013904223u;
    return state_ / 4294967296.0;
  }

 private:
  std::uint32_t state_;
};

inline void add_grain(Snapshot& s, double x, double y, double vx, double vy, double d, bool fixed) {
  s.x.push_back(static_cast<float>(x));
  s.y.push_back(static_cast<float>(y));
  s.vx.push_back(static_cast<float>(vx));
  s.vy.push_back(static_cast<float>(vy));
  s.d.push_back(static_cast<float>(d));
  s.fixed.push_back(fixed ? 1 : 0);
}

/// The snapshot with only its grains whose centre lies below h0 + `above_h0` (m): the bed and
/// floor, without the grains in flight (so nothing moves under a frame's header).
inline Snapshot grains_below(const Snapshot& s, double above_h0) {
  Snapshot kept = s;
  kept.x.clear(), kept.y.clear(), kept.vx.clear(), kept.vy.clear(), kept.d.clear();
  kept.fixed.clear();
  for (std::size_t i = 0; i < s.x.size(); ++i)
    if (s.y[i] < s.h0 + above_h0)
      add_grain(kept, s.x[i], s.y[i], s.vx[i], s.vy[i], s.d[i], s.fixed[i]);
  return kept;
}

/// Profiles on a grid of 0.25 D over the whole height: log law of u_star above h0 (roughness
/// D/30), the wind in force slowed near the bed, and bed-peaked concentration and momentum.
inline void add_profiles(Snapshot& s) {
  const double D = s.d_mean, y0 = D / 30, kappa = 0.4;
  for (double y = 0; y <= s.height + 1e-12; y += 0.25 * D) {
    const double above = y - s.h0;
    const double log_law = above > y0 ? s.u_star / kappa * std::log(above / y0) : 0.0;
    const double slowed = 1 - 0.45 * std::exp(-std::max(0.0, above) / (6 * D));
    s.profile_y.push_back(static_cast<float>(y));
    s.wind_u_log.push_back(static_cast<float>(log_law));
    s.wind_u.push_back(static_cast<float>(log_law * slowed));
    s.concentration.push_back(
        static_cast<float>(above < 0 ? 0.58 : 0.58 * std::exp(-above / (1.5 * D))));
    s.momentum.push_back(
        static_cast<float>(above < 0 ? 0.0 : 40.0 * above / (3 * D) * std::exp(-above / (3 * D))));
  }
}

/// Grains in a periodic domain of width_d x height_d grain diameters: one fixed floor row,
/// `grains` mobile ones (85 % packed in rows, the rest in flight), D = 200 um.
inline Snapshot saltation_snapshot(int grains, double width_d = 250, double height_d = 75,
                                   std::uint32_t seed = 1) {
  Snapshot s;
  s.frame = 0;
  s.t = 1.25;
  s.theta = 0.1;
  s.u_star = 0.35;
  s.q_tilde = 1.7;
  s.d_mean = 200e-6;
  const double D = s.d_mean;
  s.width = width_d * D;
  s.height = height_d * D;
  Lcg random(seed);

  const int per_row = static_cast<int>(width_d);
  for (int i = 0; i < per_row; ++i) add_grain(s, (i + 0.5) * D, 0.5 * D, 0, 0, D, true);
  const int packed = static_cast<int>(0.85 * grains);
  for (int i = 0; i < packed; ++i) {
    const int row = i / per_row;
    const double x = (i % per_row + 0.5 + 0.5 * (row % 2)) * D;
    const double d = D * (0.9 + 0.2 * random.uniform());
    add_grain(s, x, (1.4 + 0.87 * row) * D, 0.02 * (random.uniform() - 0.5),
              0.02 * (random.uniform() - 0.5), d, false);
  }
  s.h0 = (1.4 + 0.87 * ((packed + per_row - 1) / per_row)) * D;
  for (int i = packed; i < grains; ++i) {
    const double above = 25 * D * random.uniform() * random.uniform();
    const double vx = 0.15 * above / D * (0.6 + 0.8 * random.uniform());
    add_grain(s, s.width * random.uniform(), s.h0 + 0.5 * D + above, vx,
              0.8 * (random.uniform() - 0.5), D * (0.9 + 0.2 * random.uniform()), false);
  }
  add_profiles(s);
  return s;
}

}  // namespace saltation::render::testing
