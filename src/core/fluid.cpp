#include "core/fluid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "core/drag.h"
#include "core/exposure.h"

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
  if constexpr (kLift) a.lift_y = lift_scale * cdv * law.over_speed(-rx, vr2) * dudy;
  return a;
}

}  // namespace

FluidForces::FluidForces(const Model& model)
    : law_(model.effects.drag),
      precision_(model.effects.drag_precision),
      integrator_(model.effects.drag_integrator),
      rho_a_(model.rho_a),
      mu_(model.mu),
      d_mean_(model.d_mean),
      rho_s_(model.rho_s),
      dt_(model.dt),
      feedback_(model.effects.feedback),
      exposure_(model.effects.exposure) {
  if (law_ == DragLaw::kNone)
    throw std::logic_error("FluidForces: no drag law (the world builds no fluid pass then)");
  set_lift(model.effects.lift);
}

void FluidForces::set_lift(double c_l) {
  lift_ = c_l;
  lift_scale_ = 3.0 * rho_a_ * c_l / (2.0 * rho_s_);
  pick_passes();
}

void FluidForces::set_feedback(bool on) {
  feedback_ = on;
  pick_passes();
}

void FluidForces::pick_passes() {
  const bool lift = lift_ > 0;
  pass_ = pick<kForces>(law_, precision_, lift, feedback_, exposure_);
  step_ = integrator_ == DragIntegrator::kExponential
              ? pick<kExponentialStep>(law_, precision_, lift, feedback_, exposure_)
              : pick<kExplicitStep>(law_, precision_, lift, feedback_, exposure_);
}

// One compiled pass per combination of effects (no per-grain branch on what is switched off).
template <int kMode>
FluidForces::Pass FluidForces::pick(DragLaw law, DragPrecision precision, bool lift, bool feedback,
                                    bool exposure) {
  const bool on[] = {lift, feedback, exposure};
  if (law == DragLaw::kDurst) return pick_flags<DurstDrag, kMode>(on);
  return precision == DragPrecision::kSingle ? pick_flags<ChengDragSingle, kMode>(on)
                                             : pick_flags<ChengDrag, kMode>(on);
}

// The pass for the flags on[0..2] (lift, feedback, exposure), one flag at a time.
template <class Law, int kMode, bool... kOn>
FluidForces::Pass FluidForces::pick_flags(const bool* on) {
  if constexpr (sizeof...(kOn) == 3) {
    return &pass<Law, kOn..., kMode>;
  } else {
    return on[0] ? pick_flags<Law, kMode, kOn..., true>(on + 1)
                 : pick_flags<Law, kMode, kOn..., false>(on + 1);
  }
}

void FluidForces::set_grains(const Grains& g) {
  drag_scale_.resize(g.size());
  for (std::size_t i = 0; i < g.size(); ++i)
    drag_scale_[i] = 3.0 * rho_a_ / (4.0 * rho_s_ * g.d[i]);
  other_x_.resize(g.size(), 0.0);
  other_y_.resize(g.size(), 0.0);
  if (exposure_) {
    exposed_scale_ = drag_scale_;
    exposed_.clear();
  }
}

// Exposure (wind.exposure): for each grain cut by h0, the pass's inputs become those of its cap:
// the velocity relative to u_eff, the shear f u'_eff (the lift is linear in it) and the drag
// scale f 3 rho_a / (4 rho_s d) (the drag is linear in it, and the exponential integrator then
// relaxes the grain at the rate f beta). The sweeps then give f times the law with u_eff and
// u'_eff, with no branch and nothing else to change. The scan over the heights is a compare per
// grain; the caps (5 nodes of the wind each) are computed only for the few grains cut by h0.
template <bool kLift>
void FluidForces::expose(const Grains& g, const WindProfile& wind, double* rx, double* dudy) {
  for (const Exposed& e : exposed_) exposed_scale_[e.i] = drag_scale_[e.i];  // the last step's
  exposed_.clear();
  const double h0 = wind.h0();
  Exposure cap;
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
    const double y = g.y[i], r = 0.5 * g.d[i];
    if (!(y <= h0 && y + r > h0) || !exposure_of(y, r, wind, cap)) continue;
    rx[i] = g.vx[i] - cap.u;
    if constexpr (kLift) dudy[i] = cap.fraction * cap.dudy;
    exposed_scale_[i] = cap.fraction * drag_scale_[i];
    exposed_.push_back({i, cap.centroid});
  }
}

void FluidForces::set_other_accel(const Grains& g) {
  other_x_.assign(g.ax.begin(), g.ax.end());
  other_y_.assign(g.ay.begin(), g.ay.end());
}

// ---------------------------------------------------------------------------------------------
// The exponential drag integrator (wind.drag_integrator = "exponential", the default).
//
// Why: the explicit integrator keeps the drag inside velocity Verlet like any force: evaluated
// at the predicted velocity v* = v_n + dt a_n, then v_{n+1} = v_n + dt (a_n + a_{n+1})/2. Under
// the drag alone, a = -beta w with w = v - u e_x the velocity relative to the wind and
// beta = 3 rho_a C_d|w| / (4 rho_s D) = 1/tau_p (1/s), that is w_{n+1} = (1 - h + h^2/2) w_n
// with h = beta dt: it grows without bound once h > 2. For 200 um sand beta ~ 8.5/s and
// h ~ 1e-5, but for 20 um dust beta ~ 420/s (tau_p ~ 2.4 ms), and any dt > ~5 ms explodes.
//
// The step: over one step take beta and u frozen at the new position and the predicted velocity
// (as the explicit drag does), and the other accelerations a_r (gravity, contacts, walls, lift)
// at their trapezoid mean abar = (a_r,n + a_r,n+1)/2, as Verlet does. Then dw/dt = abar - beta w
// has the exact solution
//     w_{n+1} = E w_n + dt P abar,   E = e^(-h),  P = (1 - E)/h,
// i.e.  v_{n+1} = v_n - (1 - E) w_n + dt P abar   (w_n = v_n - u, u at the new position).
//  - Stable for every h: 0 < E < 1, the relative velocity decays as e^(-beta dt) and never
//    changes sign under the drag alone (no ringing, unlike the implicit trapezoid).
//  - The steady state is exact whatever dt: w = abar/beta, e.g. the terminal fall speed solves
//    beta(v) v = g exactly (with the prediction below, v* = v there).
//  - For small h, 1 - E = h (1 - h/2 + ...) and P = 1 - h/2 + ...: the update is Verlet's
//    v_n + dt (abar - beta w) up to relative O(h), so 200 um sand results move by ~1e-5 of the
//    drag's and the forces' per-step increments (no wind: nothing changes, this pass is not built).
//
// The acceleration left in g.ax/g.ay: World::move_grains (unchanged) uses it for the next
// position update x += dt v + dt^2 a/2 and the next prediction v* = v + dt a. The raw
// a_r - beta w would overshoot there (dt beta |w| > |w| once h > 1). Under the same frozen
// forces the mean acceleration over the next step is exactly
//     (w_{n+2} - w_{n+1})/dt = P (a_r,n+1 - beta w_{n+1}) = P a_r,n+1 - (1 - E) w_{n+1}/dt,
// so that is what is stored: its drag part can only bring the predicted relative velocity to 0,
// never past it (the prediction is itself an exponential step, w* = E w_{n+1} + dt P a_r), and it
// vanishes at the steady state. For h -> 0 it is the raw acceleration. Accelerations of
// World::forces_only() stay the raw ones (add()); a first step from them is a plain Verlet one.
//
// Feedback: the grain stress must be the momentum the drag really gave the grain over the step:
// m ((v_{n+1} - v_n)/dt - abar) = m (P - 1) abar - m (1 - E) w_n/dt  (-> -m beta w for h -> 0).
//
// Cost: when every grain has h < 1e-3 (sand at any sensible dt: h ~ 1e-5), P and 1 - E come
// from the series of P = (1 - e^-h)/h (exact to 2e-18), so the pass costs what the explicit drag
// plus World::finish_velocities (folded in here) cost. Otherwise (dust, coarse steps) one
// exponential (one_minus_exp_neg, branch-free) and one division per grain, in a sweep of their
// own. The sweeps are kept short on purpose: one long loop body chains the cube root, the
// exponential and the update into one dependency chain per grain and runs at its latency
// (measured: a third slower). All sweeps vectorize. Bit-deterministic like the rest: no FMA
// contraction, and which formula a step uses depends only on the state.
// ---------------------------------------------------------------------------------------------

template <class Law, bool kLift, bool kFeedback, bool kExposure, int kMode>
void FluidForces::pass(FluidForces& self, Grains& g, WindProfile& wind) {
  const Law law(self.rho_a_, self.mu_, self.d_mean_);
  const std::size_t n0 = g.n_fixed, n = g.size();
  self.rx_.resize(n);
  self.dudy_.resize(n);
  constexpr bool kExponential = kMode == kExponentialStep;
  if constexpr (kExponential) {
    self.h_.resize(n);
    self.p_.resize(n);
  }
  double* __restrict rx = self.rx_.data();
  double* __restrict dudy = self.dudy_.data();
  // Sweep 1: the wind at each grain (a log only above the bed).
  wind.sample(g.y.data(), g.vx.data(), n0, n, rx, kLift ? dudy : nullptr);
  // Sweep 1b, scalar (exposure): the cut grains' inputs become their caps'.
  if constexpr (kExposure) self.expose<kLift>(g, wind, rx, dudy);
  // Sweep 2, vectorizable: drag and lift (exponential: and the velocity update, in three parts).
  double* __restrict ax = g.ax.data();
  double* __restrict ay = g.ay.data();
  double* __restrict ox = self.other_x_.data();
  double* __restrict oy = self.other_y_.data();
  const double* __restrict ds = kExposure ? self.exposed_scale_.data() : self.drag_scale_.data();
  const double ls = self.lift_scale_;
  if constexpr (!kExponential) {
    const double* __restrict vy = g.vy.data();
#pragma omp simd
    for (std::size_t i = n0; i < n; ++i) {
      const FluidAccel a =
          relative_accel<Law, kLift>(law, ds[i], ls, rx[i], vy[i], kLift ? dudy[i] : 0.0);
      if constexpr (kMode == kForces) {  // what an exponential step after forces_only() needs
        ox[i] = ax[i];
        oy[i] = kLift ? ay[i] + a.lift_y : ay[i];
      }
      ax[i] += a.drag_x;
      ay[i] += kLift ? a.drag_y + a.lift_y : a.drag_y;
      if constexpr (kFeedback) rx[i] = a.drag_x;  // reuse: the drag for the stress tally
    }
  } else {
    double* __restrict vx = g.vx.data();
    double* __restrict vy = g.vy.data();
    const double* __restrict axo = g.ax_old.data();
    const double* __restrict ayo = g.ay_old.data();
    const double dt = self.dt_, inv_dt = 1.0 / self.dt_;
    double* __restrict hs = self.h_.data();
    double* __restrict ps = self.p_.data();
    // 2a: h = beta dt at the predicted relative velocity (what the explicit drag sees), and the
    // lift (there too) into dudy.
    double h_max = 0.0;
#pragma omp simd reduction(max : h_max)
    for (std::size_t i = n0; i < n; ++i) {
      const double wx = rx[i], wy = vy[i];
      const double vr2 = wx * wx + wy * wy;
      const double cdv = law.cd_v2(vr2);
      const double h = ds[i] * cdv * dt;
      hs[i] = h;
      h_max = h > h_max ? h : h_max;
      if constexpr (kLift) dudy[i] = ls * cdv * law.over_speed(-wx, vr2) * dudy[i];
    }
    // 2c: the velocity update, the acceleration for the next step, the drag for the tally, with
    // 1 - E and P from `coefficients`.
    auto update = [&](auto coefficients) {
#pragma omp simd
      for (std::size_t i = n0; i < n; ++i) {
        double ome, p;
        coefficients(i, ome, p);
        const double wx = rx[i], wy = vy[i];  // predicted relative velocity
        const double lift = kLift ? dudy[i] : 0.0;
        const double arx = ax[i], ary = ay[i] + lift;                       // a_r,n+1
        const double abx = 0.5 * (ox[i] + arx), aby = 0.5 * (oy[i] + ary);  // abar
        const double vnx = vx[i] - dt * axo[i], vny = wy - dt * ayo[i];     // v_n
        const double wnx = wx - dt * axo[i];                                // w_n (w_n,y = v_n,y)
        const double dvx = dt * p * abx - ome * wnx;                        // v_{n+1} - v_n
        const double dvy = dt * p * aby - ome * vny;
        vx[i] = vnx + dvx;
        vy[i] = vny + dvy;
        // Mean acceleration over the next step: P a_r,n+1 - (1 - E) w_{n+1} / dt.
        ax[i] = p * arx - ome * inv_dt * (wnx + dvx);
        ay[i] = p * ary - ome * inv_dt * (vny + dvy);
        ox[i] = arx;
        oy[i] = ary;
        if constexpr (kFeedback) rx[i] = dvx * inv_dt - abx;  // the drag's mean acceleration
      }
    };
    if (h_max < 1e-3) {
      // Every grain relaxes slowly (sand: h ~ 1e-5): P = (1 - e^-h)/h by its series, cut after
      // h^4/5! (the next term is below 2e-18 of P), and 1 - E = h P. No exponential, no division.
      update([hs](std::size_t i, double& ome, double& p) {
        const double h = hs[i];
        p = 1.0 -
            h * (1.0 / 2) * (1.0 - h * (1.0 / 3) * (1.0 - h * (1.0 / 4) * (1.0 - h * (1.0 / 5))));
        ome = h * p;
      });
    } else {
      // 2b (dust, or a coarse step): 1 - E into hs and P into ps, in a sweep of its own (one long
      // loop body would chain the cube root, the exponential and the update and run at latency).
#pragma omp simd
      for (std::size_t i = n0; i < n; ++i) {
        const double h = hs[i];
        const double ome = one_minus_exp_neg(h);
        hs[i] = ome;
        ps[i] = h > 0.0 ? ome / h : 1.0;
      }
      update([hs, ps](std::size_t i, double& ome, double& p) {
        ome = hs[i];
        p = ps[i];
      });
    }
  }
  // Sweep 3: the grain-stress tally. An exposed cap's drag is tallied at the cap's
  // centroid instead of the centre (for a grain wholly in the flow the centre is that centroid):
  // it is momentum taken from the wind above h0.
  if constexpr (kFeedback) {
    if constexpr (kExposure) {
      for (Exposed& e : self.exposed_) {
        e.drag = rx[e.i];
        rx[e.i] = 0.0;
      }
    }
    wind.add_stresses(g.y.data(), g.m.data(), rx, n0, n);
    if constexpr (kExposure) {
      for (const Exposed& e : self.exposed_) wind.add_stress(e.tally_y, g.m[e.i] * e.drag);
    }
    wind.end_step();
  }
}

FluidAccel FluidForces::accel(const Grains& g, const WindProfile& wind, std::size_t i) const {
  double ds = drag_scale_[i];
  double rx = g.vx[i] - wind.u(g.y[i]), dudy = wind.dudy(g.y[i]);
  Exposure cap;
  if (exposure_ && exposure_of(g.y[i], 0.5 * g.d[i], wind, cap)) {  // as expose() does
    rx = g.vx[i] - cap.u;
    dudy = cap.fraction * cap.dudy;
    ds = cap.fraction * drag_scale_[i];
  }
  auto with = [&](const auto& law) {
    using Law = std::decay_t<decltype(law)>;
    return lift_ > 0 ? relative_accel<Law, true>(law, ds, lift_scale_, rx, g.vy[i], dudy)
                     : relative_accel<Law, false>(law, ds, lift_scale_, rx, g.vy[i], dudy);
  };
  if (law_ == DragLaw::kDurst) return with(DurstDrag(rho_a_, mu_, d_mean_));
  return precision_ == DragPrecision::kSingle ? with(ChengDragSingle(rho_a_, mu_, d_mean_))
                                              : with(ChengDrag(rho_a_, mu_, d_mean_));
}

template <class Self, class Archive>
void FluidForces::transfer(Self& self, Archive& ar) {
  ar(self.lift_, self.lift_scale_, self.feedback_, self.drag_scale_, self.other_x_, self.other_y_,
     self.exposed_, self.exposed_scale_);
}

void FluidForces::save(StateWriter& out) const {
  transfer(*this, out);
}
void FluidForces::load(StateReader& in) {
  transfer(*this, in);
  pick_passes();  // for the lift and feedback loaded
}

}  // namespace saltation
