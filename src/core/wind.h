// The wind: the regular log profile u(y) = (u*/kappa) ln(1 + (y - h0)/y0) above the bed height
// h0, zero below, optionally weakened by the grain stress (feedback, supplement Eqs. 2-4).
//
// The profile lives on a height grid of cells. In each cell the local shear velocity u_tau is
// constant and the profile is integrated exactly:
//   u(y) = u_base + (u_tau/kappa) ln((y - h0 + y0) / (y_base - h0 + y0)),
// so without grains (u_tau = u* everywhere) it is the log profile itself, at any grid spacing.
// The grain stress seen by the profile is relaxed towards the measured one with time constant
// T_w (exact exponential, stable for any update interval): explicit coupling is unstable.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/model.h"
#include "core/state_io.h"

namespace saltation {

class WindProfile {
 public:
  /// The profile of the model: its grid, T_w and whether the grain stress modifies it.
  explicit WindProfile(const Model& model);
  /// Switches the grain-stress feedback. Either way the relaxed stress starts again from zero
  /// (the log profile) and, when on, relaxes towards the measured one within T_w.
  void set_feedback(bool on);

  /// Sets the shear velocity in force (a new Shields number).
  void set_shear(double u_star) { u_star_ = u_star; }
  /// Sets the geometric bed height (top of the resting bed, from the grains).
  void set_bed(double h0) { h0_bed_ = h0; }
  /// Adds a grain's drag force along x (N) at height y to this step's grain-stress tally.
  void add_stress(double y, double fx) { force_[cell_of(y)] += fx; }
  /// The same for grains [n0, n): force m[i] a[i] at height y[i]. The cells and forces in one
  /// sweep that vectorizes, then the sums.
  void add_stresses(const double* y, const double* m, const double* a, std::size_t n0,
                    std::size_t n);
  /// Marks the end of a step's tally (the tally is averaged over the steps since the last rebuild).
  void end_step() { ++steps_; }
  /// Rebuilds h0 and the profile; `elapsed` is the simulated time since the last rebuild (s).
  void rebuild(double elapsed);

  /// Wind speed (m/s) at height y.
  double u(double y) const {
    if (y <= h0_) return 0.0;
    return u_above(std::max(cell_of(y), k_h0_), y - h0_ + y0_);
  }
  /// For grains [n0, n) at heights y moving at vx: rx[i] = vx[i] - u(y[i]) and, when dudy is not
  /// null, dudy[i] = du/dy there. Grains at or below h0 (most of them) see no wind; a
  /// branch-free sweep lists the others, and only those take a logarithm.
  void sample(const double* y, const double* vx, std::size_t n0, std::size_t n, double* rx,
              double* dudy);
  /// du/dy (1/s) at height y.
  double dudy(double y) const {
    if (y <= h0_) return 0.0;
    const int k = std::max(cell_of(y), k_h0_);
    return slope_[k] / (y - h0_ + y0_);
  }
  /// The unmodified log profile at the same h0 (m/s).
  double u_log(double y) const {
    return y <= h0_ ? 0.0 : u_star_ / kappa_ * std::log1p((y - h0_) / y0_);
  }
  /// Local shear velocity u_tau (m/s) at height y.
  double u_tau(double y) const {
    if (y <= h0_) return 0.0;
    return slope_[std::max(cell_of(y), k_h0_)] * kappa_;
  }
  /// Grain stress tau_g (Pa) seen by the profile at node k (height k * grid).
  double stress_at_node(int k) const { return tau_[k]; }

  double h0() const { return h0_; }          // m, effective bed height (after the 0.1 u* rule)
  double h0_bed() const { return h0_bed_; }  // m, geometric bed height
  double u_star() const { return u_star_; }
  int cells() const { return cells_; }
  double grid() const { return grid_; }
  bool feedback() const { return feedback_; }

  /// The evolving state, for a checkpoint (state_io.h): load() into an object built from the
  /// same model restores it exactly.
  void save(StateWriter& out) const;
  void load(StateReader& in);

 private:
  template <class Self, class Archive>
  static void transfer(Self& self, Archive& ar);
  int cell_of(double y) const { return std::clamp(static_cast<int>(y * inv_grid_), 0, cells_ - 1); }
  // u in cell k >= k_h0_ at z = y - h0 + y0.
  double u_above(int k, double z) const {
    return base_u_[k] + slope_[k] * std::log(z * inv_base_[k]);
  }

  double grid_, inv_grid_, kappa_, y0_, rho_a_, area_, relaxation_;
  bool feedback_;
  int cells_;
  double u_star_ = 0, h0_bed_ = 0, h0_ = 0;
  int k_h0_ = 0;
  long steps_ = 0;
  std::vector<double> force_;                      // N, drag tally per cell (summed over steps)
  std::vector<double> tau_;                        // Pa, relaxed grain stress at nodes 0..cells
  std::vector<double> base_u_, slope_, inv_base_;  // per cell: u at its base, u_tau/kappa, 1/z_base
  std::vector<int> tally_cell_;                    // scratch of add_stresses
  std::vector<std::uint32_t> above_;               // scratch of sample: the grains above h0
  std::vector<double> tally_force_;
};

}  // namespace saltation
