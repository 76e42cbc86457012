// Fluid forces on grains: drag (Cheng or Durst) in the wind u(y), lift from the shear (paper
// Eq. 5), optionally on the exposed caps of grains cut by h0 (exposure.h), and the grain-stress
// tally that feeds the wind back. The pass is compiled for each combination of effects, so an
// effect the scene does not name costs nothing in the step.
#pragma once

#include <cstddef>
#include <vector>

#include "core/grains.h"
#include "core/model.h"
#include "core/wind.h"

namespace saltation {

/// The fluid acceleration of one grain, term by term (m/s^2).
struct FluidAccel {
  double drag_x = 0, drag_y = 0, lift_y = 0;
};

class FluidForces {
 public:
  /// The model's drag law and integrator (see step()), lift (C_l = c_l C_d), exposure (drag and
  /// lift on the exposed caps of grains whose centre is at or below h0 and whose top is above
  /// it) and feedback (tally the grain stress for the profile). Needs a drag law.
  explicit FluidForces(const Model& model);
  /// Switches lift (c_l; 0 = off) or the grain-stress tally: the pass is picked again, so an
  /// effect switched off costs nothing.
  void set_lift(double c_l);
  void set_feedback(bool on);

  /// Adds drag and lift to g.ax/g.ay of every mobile grain (velocities: the predicted ones) and,
  /// with feedback, tallies the grain stress into the profile: the forces as they are, for
  /// World::forces_only(). Also records the other accelerations for a following step().
  void add(Grains& g, WindProfile& wind) { pass_(*this, g, wind); }
  /// The fluid part of a step. On entry g.ax/g.ay hold every other acceleration at the new
  /// positions (velocities: the predicted ones). Explicit: as add() (the world then completes the
  /// Verlet velocity update). Exponential: adds lift, relaxes the velocity exactly under the drag
  /// (the velocity update is done here), leaves in g.ax/g.ay the mean acceleration to expect over
  /// the next step (for its position update and prediction) and tallies the drag's momentum for
  /// the profile. Derivation in fluid.cpp.
  void step(Grains& g, WindProfile& wind) { step_(*this, g, wind); }
  bool exponential() const { return integrator_ == DragIntegrator::kExponential; }
  /// Records g.ax/g.ay as the non-fluid accelerations of the current state (after forces are
  /// recomputed without the fluid, World::forces_only(..., fluid = false)).
  void set_other_accel(const Grains& g);
  /// The same accelerations for one grain, term by term (diagnostics, measurements, tests).
  FluidAccel accel(const Grains& g, const WindProfile& wind, std::size_t i) const;

  bool lift_on() const { return lift_ > 0; }
  double lift() const { return lift_; }
  bool feedback_on() const { return feedback_; }
  bool exposure_on() const { return exposure_; }
  DragLaw law() const { return law_; }
  DragPrecision precision() const { return precision_; }

  /// Per-mass drag factor 3 rho_a / (4 rho_s d) of each grain (set when grains change).
  void set_grains(const Grains& g);

  /// The evolving state, for a checkpoint (state_io.h): load() into an object built from the
  /// same model restores it exactly.
  void save(StateWriter& out) const;
  void load(StateReader& in);

 private:
  template <class Self, class Archive>
  static void transfer(Self& self, Archive& ar);
  // kMode: what a pass is for (add(), or step() with either integrator).
  static constexpr int kForces = 0, kExplicitStep = 1, kExponentialStep = 2;
  template <class Law, bool kLift, bool kFeedback, bool kExposure, int kMode>
  static void pass(FluidForces& self, Grains& g, WindProfile& wind);
  using Pass = void (*)(FluidForces&, Grains&, WindProfile&);
  template <int kMode>
  static Pass pick(DragLaw law, DragPrecision precision, bool lift, bool feedback, bool exposure);
  template <class Law, int kMode, bool... kOn>
  static Pass pick_flags(const bool* on);
  void pick_passes();
  template <bool kLift>
  void expose(const Grains& g, const WindProfile& wind, double* rx, double* dudy);

  DragLaw law_;
  DragPrecision precision_;
  DragIntegrator integrator_;
  double rho_a_, mu_, d_mean_, rho_s_;
  double dt_;        // s, the step
  double lift_ = 0;  // c_l
  double lift_scale_ =
      0;  // 3 rho_a c_l / (2 rho_s): lift acceleration per (C_d|v_r|) (u - v_x)/|v_r| u'
  bool feedback_;
  bool exposure_;
  std::vector<double> drag_scale_;  // 1/m, 3 rho_a / (4 rho_s d_i)
  Pass pass_ = nullptr;             // forces only (add)
  Pass step_ = nullptr;             // the step's pass (step)
  // Scratch of the pass: relative velocity (then the drag), shear (then the lift), and for the
  // exponential integrator beta dt (then 1 - E) and P.
  std::vector<double> rx_, dudy_, h_, p_;
  // Non-fluid acceleration (gravity, contacts, walls; lift included) of each grain at the last
  // force evaluation, m/s^2: the old half of the trapezoid in step().
  std::vector<double> other_x_, other_y_;
  // Exposure: the grains cut by h0 in this step, and the drag scale the pass uses, which is
  // drag_scale_ with theirs multiplied by their exposed fraction f.
  struct Exposed {
    std::size_t i;    // the grain
    double tally_y;   // m, its cap's centroid, where its drag enters the grain-stress tally
    double drag = 0;  // m/s^2, its drag along x for the tally
  };
  std::vector<Exposed> exposed_;
  std::vector<double> exposed_scale_;
};

}  // namespace saltation
