#include "core/wind.h"

namespace saltation {

WindProfile::WindProfile(const Model& model)
    : grid_(model.wind_grid),
      inv_grid_(1.0 / model.wind_grid),
      kappa_(model.kappa),
      y0_(model.y0),
      rho_a_(model.rho_a),
      area_(model.area),
      relaxation_(model.relaxation),
      feedback_(model.effects.feedback),
      cells_(std::max(1, static_cast<int>(std::ceil(model.height / model.wind_grid)))),
      u_star_(model.u_star) {
  force_.assign(cells_, 0.0);
  tau_.assign(cells_ + 1, 0.0);
  base_u_.assign(cells_, 0.0);
  slope_.assign(cells_, 0.0);
  inv_base_.assign(cells_, 1.0);
  rebuild(0.0);
}

void WindProfile::set_feedback(bool on) {
  feedback_ = on;
  std::fill(force_.begin(), force_.end(), 0.0);
  std::fill(tau_.begin(), tau_.end(), 0.0);
  steps_ = 0;
}

void WindProfile::sample(const double* y, const double* vx, std::size_t n0, std::size_t n,
                         double* rx, double* dudy) {
  const double h0 = h0_;
  // Branch-free: in grain order the bed and the air alternate at random, and a branch per grain
  // would be mispredicted for every airborne one.
  above_.resize(n);
  std::size_t m = 0;
  for (std::size_t i = n0; i < n; ++i) {
    rx[i] = vx[i];
    above_[m] = static_cast<std::uint32_t>(i);
    m += y[i] > h0;
  }
  if (dudy)
    for (std::size_t i = n0; i < n; ++i) dudy[i] = 0.0;
  for (std::size_t q = 0; q < m; ++q) {
    const std::size_t i = above_[q];
    const int k = std::max(cell_of(y[i]), k_h0_);
    const double z = y[i] - h0 + y0_;
    rx[i] = vx[i] - u_above(k, z);
    if (dudy) dudy[i] = slope_[k] / z;
  }
}

void WindProfile::add_stresses(const double* y, const double* m, const double* a, std::size_t n0,
                               std::size_t n) {
  tally_cell_.resize(n);
  tally_force_.resize(n);
  int* __restrict cell = tally_cell_.data();
  double* __restrict f = tally_force_.data();
#pragma omp simd
  for (std::size_t i = n0; i < n; ++i) {
    cell[i] = cell_of(y[i]);
    f[i] = m[i] * a[i];
  }
  for (std::size_t i = n0; i < n; ++i) force_[cell[i]] += f[i];
}

void WindProfile::rebuild(double elapsed) {
  std::vector<double> u_tau(cells_, u_star_);
  h0_ = h0_bed_;
  if (feedback_) {
    // Measured stress at node k: drag on all grains above it, averaged over the tally's steps,
    // per bed area. Relax the profile's stress towards it: tau += (1 - e^(-dt/T_w)) (new - tau).
    if (steps_ > 0) {
      const double alpha = -std::expm1(-elapsed / relaxation_);
      double above = 0;
      for (int k = cells_ - 1; k >= 0; --k) {
        above += force_[k];
        const double measured = above / (static_cast<double>(steps_) * area_);
        tau_[k] += alpha * (measured - tau_[k]);
      }
    }
    std::fill(force_.begin(), force_.end(), 0.0);
    steps_ = 0;
    // u_tau = u* sqrt(1 - tau/(rho_a u*^2)), clamped to [0, u*]; tau from the cell's two nodes.
    const double full = rho_a_ * u_star_ * u_star_;
    for (int k = 0; k < cells_; ++k) {
      const double tau = 0.5 * (tau_[k] + tau_[k + 1]);
      u_tau[k] = full > 0 ? u_star_ * std::sqrt(std::clamp(1.0 - tau / full, 0.0, 1.0)) : 0.0;
    }
    // Cells from the bed up where u_tau < 0.1 u* hold bed grains: h0 moves to their top.
    for (int k = cell_of(h0_); k < cells_ && u_tau[k] < 0.1 * u_star_; ++k) h0_ = (k + 1) * grid_;
  }
  // Integrate du/dy = u_tau / (kappa (y - h0 + y0)) upward from u(h0) = 0, exactly per cell.
  k_h0_ = cell_of(h0_);
  double u = 0;
  for (int k = k_h0_; k < cells_; ++k) {
    const double y_base = std::max(k * grid_, h0_);
    const double z_base = y_base - h0_ + y0_;
    base_u_[k] = u;
    slope_[k] = u_tau[k] / kappa_;
    inv_base_[k] = 1.0 / z_base;
    const double z_top = (k + 1) * grid_ - h0_ + y0_;
    u += slope_[k] * std::log(z_top / z_base);
  }
}

template <class Self, class Archive>
void WindProfile::transfer(Self& self, Archive& ar) {
  ar(self.feedback_, self.u_star_, self.h0_bed_, self.h0_, self.k_h0_, self.steps_, self.force_,
     self.tau_, self.base_u_, self.slope_, self.inv_base_);
}

void WindProfile::save(StateWriter& out) const {
  transfer(*this, out);
}
void WindProfile::load(StateReader& in) {
  transfer(*this, in);
}

}  // namespace saltation
