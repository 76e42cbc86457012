// Fluid forces on grains: drag (Cheng or Durst) in the wind u(y), lift from the shear (paper
// Eq. 5), and the grain-stress tally that feeds the wind back. The pass is compiled for each
// combination of effects, so an effect the scene does not name costs nothing in the step.
#pragma once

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
  /// lift: c_l (C_l = c_l C_d; 0 = off); feedback: tally the grain stress for the profile.
  FluidForces(const Model& model, DragLaw law, double lift, bool feedback);

  /// Adds drag and lift to g.ax/g.ay of every mobile grain (velocities: the predicted ones) and,
  /// with feedback, tallies the grain stress into the profile.
  void add(Grains& g, WindProfile& wind) { pass_(*this, g, wind); }
  /// The same accelerations for one grain, term by term (diagnostics, measurements, tests).
  FluidAccel accel(const Grains& g, const WindProfile& wind, std::size_t i) const;

  bool lift_on() const { return lift_ > 0; }
  bool feedback_on() const { return feedback_; }
  DragLaw law() const { return law_; }

  /// Per-mass drag factor 3 rho_a / (4 rho_s d) of each grain (set when grains change).
  void set_grains(const Grains& g);

 private:
  template <class Law, bool kLift, bool kFeedback>
  static void pass(FluidForces& self, Grains& g, WindProfile& wind);
  using Pass = void (*)(FluidForces&, Grains&, WindProfile&);

  DragLaw law_;
  double rho_a_, mu_, d_mean_, rho_s_;
  double lift_;        // c_l
  double lift_scale_;  // 3 rho_a c_l / (2 rho_s): lift acceleration per (C_d|v_r|) (u - v_x)/|v_r| u'
  bool feedback_;
  std::vector<double> drag_scale_;  // 1/m, 3 rho_a / (4 rho_s d_i)
  Pass pass_ = nullptr;
  std::vector<double> rx_, dudy_;  // scratch of the pass: relative velocity, shear, drag
};

}  // namespace saltation
