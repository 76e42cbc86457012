#include "core/contacts.h"

#include <cmath>

namespace saltation {

namespace {

// One pass over a pair list. kBothMobile: j and i both move (else i is frozen and only j moves).
// kMark: flag both grains of each touching pair in `touching`.
template <Damping kDamping, ContactMass kMass, bool kBothMobile, bool kMark>
void pair_pass(const ContactLaw& law, const std::vector<Pair>& pairs, double width, Grains& g,
               std::uint8_t* touching) {
  const double k = law.k, gamma = law.gamma;
  double* __restrict ax = g.ax.data();
  double* __restrict ay = g.ay.data();
  const double* __restrict x = g.x.data();
  const double* __restrict y = g.y.data();
  const double* __restrict vx = g.vx.data();
  const double* __restrict vy = g.vy.data();
  const double* __restrict d = g.d.data();
  const double* __restrict m = g.m.data();
  for (const Pair& p : pairs) {
    const std::uint32_t i = p.i, j = p.j;
    const double dx = periodic_dx(x[j] - x[i], width);
    const double dy = y[j] - y[i];
    const double reach = 0.5 * (d[i] + d[j]);
    const double r2 = dx * dx + dy * dy;
    if (r2 >= reach * reach) continue;
    if constexpr (kMark) touching[i] = touching[j] = 1;
    const double r = std::sqrt(r2);
    const double nx = dx / r, ny = dy / r;  // from i to j
    const double xi = reach - r;
    const double rvx = vx[i] - vx[j], rvy = vy[i] - vy[j];  // v_ij
    // Per-mass scale of the force on i and on j (1 for the paper's law).
    double si = 1.0, sj = 1.0;
    if constexpr (kMass == ContactMass::kReduced && kBothMobile) {
      const double meff = 2.0 * m[i] * m[j] / (m[i] + m[j]);
      si = meff / m[i];
      sj = meff / m[j];
    }
    double fx, fy;  // acceleration of i per unit scale, pointing along the force on i
    if constexpr (kDamping == Damping::kNormal) {
      const double f = k * xi + gamma * (rvx * nx + rvy * ny);
      fx = -f * nx;
      fy = -f * ny;
    } else {
      fx = -k * xi * nx - gamma * rvx;
      fy = -k * xi * ny - gamma * rvy;
    }
    if constexpr (kBothMobile) {
      ax[i] += si * fx;
      ay[i] += si * fy;
    }
    ax[j] -= sj * fx;
    ay[j] -= sj * fy;
  }
}

template <Damping kDamping, ContactMass kMass, bool kMark>
void all_pairs(const Model& model, const NeighborList& pairs, Grains& g, std::uint8_t* touching) {
  pair_pass<kDamping, kMass, true, kMark>(model.grain, pairs.mobile_pairs(), model.width, g,
                                          touching);
  // A frozen floor grain acts like the wall: xi'' = -k xi - gamma xi' with the grain gamma.
  pair_pass<kDamping, kMass, false, kMark>(model.grain, pairs.fixed_pairs(), model.width, g,
                                           touching);
}

template <bool kMark>
void all_laws(const Model& model, const NeighborList& pairs, Grains& g, std::uint8_t* touching) {
  const bool full = model.damping == Damping::kFull;
  const bool reduced = model.mass == ContactMass::kReduced;
  if (!full && !reduced)
    all_pairs<Damping::kNormal, ContactMass::kOwn, kMark>(model, pairs, g, touching);
  if (!full && reduced)
    all_pairs<Damping::kNormal, ContactMass::kReduced, kMark>(model, pairs, g, touching);
  if (full && !reduced)
    all_pairs<Damping::kFull, ContactMass::kOwn, kMark>(model, pairs, g, touching);
  if (full && reduced)
    all_pairs<Damping::kFull, ContactMass::kReduced, kMark>(model, pairs, g, touching);
}

}  // namespace

void add_contact_forces(const Model& model, const NeighborList& pairs, Grains& g,
                        std::uint8_t* touching) {
  if (touching)
    all_laws<true>(model, pairs, g, touching);
  else
    all_laws<false>(model, pairs, g, nullptr);
}

namespace {

// Branch-free (a select per wall): nearly every grain touches neither wall, and a branch per
// grain kept the loop from vectorizing. Adding the 0 of an untouched wall changes nothing.
template <bool kFull>
void wall_pass(const Model& model, Grains& g) {
  const double kb = model.bottom.k, gb = model.bottom.gamma;
  const double kt = model.top.k, gt = model.top.gamma;
  const double top = model.height;
  double* __restrict ax = g.ax.data();
  double* __restrict ay = g.ay.data();
  const double* __restrict y = g.y.data();
  const double* __restrict vx = g.vx.data();
  const double* __restrict vy = g.vy.data();
  const double* __restrict d = g.d.data();
#pragma omp simd
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
    const double r = 0.5 * d[i];
    const double xi_b = r - y[i];        // overlap with the bottom wall; n points down, v_n = -vy
    const double xi_t = y[i] + r - top;  // overlap with the top wall; n points up, v_n = vy
    ay[i] += xi_b > 0 ? kb * xi_b - gb * vy[i] : 0.0;
    ay[i] -= xi_t > 0 ? kt * xi_t + gt * vy[i] : 0.0;
    if constexpr (kFull) {
      ax[i] -= xi_b > 0 ? gb * vx[i] : 0.0;
      ax[i] -= xi_t > 0 ? gt * vx[i] : 0.0;
    }
  }
}

}  // namespace

void add_wall_forces(const Model& model, Grains& g) {
  if (model.damping == Damping::kFull)
    wall_pass<true>(model, g);
  else
    wall_pass<false>(model, g);
}

namespace {

bool touches_a_wall(const Model& model, const Grains& g, std::size_t i) {
  const double r = 0.5 * g.d[i];
  return g.y[i] < r || g.y[i] + r > model.height;
}

}  // namespace

void count_contacts(const Model& model, const NeighborList& pairs, const Grains& g,
                    std::vector<std::uint8_t>& count) {
  count.assign(g.size(), 0);
  auto touch = [&](const std::vector<Pair>& list) {
    for (const Pair& p : list) {
      const double dx = periodic_dx(g.x[p.j] - g.x[p.i], model.width);
      const double dy = g.y[p.j] - g.y[p.i];
      const double reach = 0.5 * (g.d[p.i] + g.d[p.j]);
      if (dx * dx + dy * dy < reach * reach) {
        if (count[p.i] < 255) ++count[p.i];
        if (count[p.j] < 255) ++count[p.j];
      }
    }
  };
  touch(pairs.mobile_pairs());
  touch(pairs.fixed_pairs());
  for (std::size_t i = g.n_fixed; i < g.size(); ++i)
    if (touches_a_wall(model, g, i) && count[i] < 255) ++count[i];
}

void mark_wall_contacts(const Model& model, const Grains& g, std::uint8_t* touching) {
  for (std::size_t i = g.n_fixed; i < g.size(); ++i)
    if (touches_a_wall(model, g, i)) touching[i] = 1;
}

double contact_energy(const Model& model, const NeighborList& pairs, const Grains& g) {
  double e = 0;
  auto add = [&](const std::vector<Pair>& list, bool both) {
    for (const Pair& p : list) {
      const double dx = periodic_dx(g.x[p.j] - g.x[p.i], model.width);
      const double dy = g.y[p.j] - g.y[p.i];
      const double reach = 0.5 * (g.d[p.i] + g.d[p.j]);
      const double r = std::sqrt(dx * dx + dy * dy);
      if (r >= reach) continue;
      const double xi = reach - r;
      double meff = g.m[p.j];
      if (both) {
        meff = model.mass == ContactMass::kReduced
                   ? 2.0 * g.m[p.i] * g.m[p.j] / (g.m[p.i] + g.m[p.j])
                   : g.m[p.i];  // the paper's law is conservative only for equal masses
      }
      e += 0.5 * meff * model.grain.k * xi * xi;
    }
  };
  add(pairs.mobile_pairs(), true);
  add(pairs.fixed_pairs(), false);
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
    const double r = 0.5 * g.d[i];
    const double xb = r - g.y[i], xt = g.y[i] + r - model.height;
    if (xb > 0) e += 0.5 * g.m[i] * model.bottom.k * xb * xb;
    if (xt > 0) e += 0.5 * g.m[i] * model.top.k * xt * xt;
  }
  return e;
}

}  // namespace saltation
