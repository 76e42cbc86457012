#include "core/fluid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/drag.h"

namespace saltation {

namespace {

// Drag and lift of one grain whose velocity relative to the wind is (rx, vy) and which sits where
// the wind's shear is dudy. Drag: -(3 rho_a/(4 rho_s D)) C_d|v_r| v_r. Lift (paper Eq. 5 for
// u = u(y)): (3 rho_a c_l/(2 rho_s)) C_d (u - v_x) u'; C_d is written as C_d|v_r| / |v_r| and
// (u - v_x)/|v_r| is bounded, so it is finite at v_r = 0. Branch-free: the pass vectorizes.
template <class Law, bool kLift>
inline FluidAccel relative_accel(const Law& law, double drag_scale, double lift_scale, double rx,
                                 double vy, double dudy) {
  const double vr2 = rx * rx + vy * vy;
  const double cdv = law.cd_v2(vr2);
  const double beta = drag_scale * cdv;
  FluidAccel a{-beta * rx, -beta * vy, 0.0};
  if constexpr (kLift) {
    const double vr = std::sqrt(vr2);
    // |rx| <= vr, and rx = 0 when vr = 0; adding 1e-300 avoids 0/0 and rounds away otherwise.
    a.lift_y = lift_scale * cdv * (-rx / (vr + 1e-300)) * dudy;
  }
  return a;
}

}  // namespace

FluidForces::FluidForces(const Model& model, DragLaw law, double lift, bool feedback)
    : law_(law),
      rho_a_(model.rho_a),
      mu_(model.mu),
      d_mean_(model.d_mean),
      rho_s_(model.rho_s),
      lift_(lift),
      lift_scale_(3.0 * model.rho_a * lift / (2.0 * model.rho_s)),
      feedback_(feedback) {
  const bool lift_on = lift > 0;
  // One compiled pass per combination of effects (no per-grain branch on what is switched off).
  if (law == DragLaw::kCheng) {
    pass_ = lift_on ? (feedback ? &pass<ChengDrag, true, true> : &pass<ChengDrag, true, false>)
                    : (feedback ? &pass<ChengDrag, false, true> : &pass<ChengDrag, false, false>);
  } else if (law == DragLaw::kDurst) {
    pass_ = lift_on ? (feedback ? &pass<DurstDrag, true, true> : &pass<DurstDrag, true, false>)
                    : (feedback ? &pass<DurstDrag, false, true> : &pass<DurstDrag, false, false>);
  } else {
    throw std::logic_error("FluidForces: no drag law (the world builds no fluid pass then)");
  }
}

void FluidForces::set_grains(const Grains& g) {
  drag_scale_.resize(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) drag_scale_[i] = 3.0 * rho_a_ / (4.0 * rho_s_ * g.d[i]);
}

template <class Law, bool kLift, bool kFeedback>
void FluidForces::pass(FluidForces& self, Grains& g, WindProfile& wind) {
  const Law law(self.rho_a_, self.mu_, self.d_mean_);
  const std::size_t n0 = g.n_fixed, n = g.size();
  self.rx_.resize(n);
  self.dudy_.resize(n);
  double* __restrict rx = self.rx_.data();
  double* __restrict dudy = self.dudy_.data();
  // Sweep 1, scalar: the wind at each grain (a log only above the bed).
  for (std::size_t i = n0; i < n; ++i) {
    rx[i] = g.vx[i] - wind.u(g.y[i]);
    if constexpr (kLift) dudy[i] = wind.dudy(g.y[i]);
  }
  // Sweep 2, vectorizable: drag and lift.
  double* __restrict ax = g.ax.data();
  double* __restrict ay = g.ay.data();
  const double* __restrict vy = g.vy.data();
  const double* __restrict ds = self.drag_scale_.data();
  const double ls = self.lift_scale_;
#pragma omp simd
  for (std::size_t i = n0; i < n; ++i) {
    const FluidAccel a = relative_accel<Law, kLift>(law, ds[i], ls, rx[i], vy[i], kLift ? dudy[i] : 0.0);
    ax[i] += a.drag_x;
    ay[i] += kLift ? a.drag_y + a.lift_y : a.drag_y;
    if constexpr (kFeedback) rx[i] = a.drag_x;  // reuse: the drag for the stress tally
  }
  // Sweep 3, scalar: the grain-stress tally.
  if constexpr (kFeedback) {
    for (std::size_t i = n0; i < n; ++i) wind.add_stress(g.y[i], g.m[i] * rx[i]);
    wind.end_step();
  }
}

FluidAccel FluidForces::accel(const Grains& g, const WindProfile& wind, std::size_t i) const {
  const double ds = drag_scale_[i];
  const double rx = g.vx[i] - wind.u(g.y[i]), dudy = wind.dudy(g.y[i]);
  if (law_ == DragLaw::kCheng) {
    const ChengDrag law(rho_a_, mu_, d_mean_);
    return lift_ > 0 ? relative_accel<ChengDrag, true>(law, ds, lift_scale_, rx, g.vy[i], dudy)
                     : relative_accel<ChengDrag, false>(law, ds, lift_scale_, rx, g.vy[i], dudy);
  }
  const DurstDrag law(rho_a_, mu_, d_mean_);
  return lift_ > 0 ? relative_accel<DurstDrag, true>(law, ds, lift_scale_, rx, g.vy[i], dudy)
                   : relative_accel<DurstDrag, false>(law, ds, lift_scale_, rx, g.vy[i], dudy);
}

}  // namespace saltation
