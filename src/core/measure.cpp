#include "core/measure.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace saltation {

void add_sphere_volume(std::vector<double>& bins, double bin, double y, double d) {
  // Volume of a sphere of radius r below height z above its centre: pi (r^2 z - z^3/3) + 2 pi
  // r^3/3.
  const double r = 0.5 * d;
  auto below = [r](double z) {
    z = std::clamp(z, -r, r);
    return M_PI * (r * r * z - z * z * z / 3.0);
  };
  const long n = static_cast<long>(bins.size());
  const long first = std::clamp(static_cast<long>(std::floor((y - r) / bin)), 0L, n - 1);
  const long last = std::clamp(static_cast<long>(std::floor((y + r) / bin)), 0L, n - 1);
  for (long k = first; k <= last; ++k) {
    const double lo = k == 0 ? -r : static_cast<double>(k) * bin - y;  // bin 0 takes what is below
    const double hi = k == n - 1 ? r : static_cast<double>(k + 1) * bin - y;
    bins[k] += below(hi) - below(lo);
  }
}

Recorder::Recorder(const Model& model)
    : model_(model),
      window_start_(model.measure.window_start),
      blocks_(model.measure.blocks),
      stop_flux_(model.measure.stop_flux),
      bin_(model.measure.profile_bin) {
  const std::size_t n = static_cast<std::size_t>(std::ceil(model.height / bin_));
  u_sum_.assign(n, 0.0);
  ulog_sum_.assign(n, 0.0);
  utau_sum_.assign(n, 0.0);
  conc_sum_.assign(n, 0.0);
  mom_sum_.assign(n, 0.0);
}

void Recorder::sample(World& world) {
  world.refresh_bed_height();
  Sample s;
  s.t = world.time();
  s.theta = world.theta();
  s.q = world.flux();
  s.q_tilde = s.q / model_.q_unit;
  s.q_tilde_air = world.flux_above_bed() / model_.q_unit;
  s.airborne = world.airborne();
  s.h0 = world.h0();
  s.kinetic_energy = world.kinetic_energy();
  // Every grain's state is finite (World::check), but a derived number can still be NaN: q~
  // with q_unit = 0, say. A time series with NaN in it is a failed run, not a result.
  for (const double v : {s.q, s.q_tilde, s.q_tilde_air, s.h0, s.kinetic_energy}) {
    if (std::isfinite(v)) continue;
    std::ostringstream cause;
    cause << "a measured quantity is not a number (q = " << s.q
          << " kg/(m s), q_unit = " << model_.q_unit << " kg/(m s), q~ = " << s.q_tilde
          << ", h0 = " << s.h0 << " m, kinetic energy = " << s.kinetic_energy << " J)";
    throw NumericalError(world.steps(), s.t, -1, cause.str());
  }
  samples_.push_back(s);
}

void Recorder::sample_profiles(const World& world) {
  const std::size_t n = u_sum_.size();
  if (const WindProfile* wind = world.wind()) {
    for (std::size_t b = 0; b < n; ++b) {
      const double y = (static_cast<double>(b) + 0.5) * bin_;
      u_sum_[b] += wind->u(y);
      ulog_sum_[b] += wind->u_log(y);
      utau_sum_[b] += wind->u_tau(y);
    }
  }
  const Grains& g = world.grains();
  const double cell = model_.area * bin_;  // m^3, volume of a bin
  auto bin_of = [&](double y) {
    return static_cast<std::size_t>(std::clamp(y / bin_, 0.0, static_cast<double>(n - 1)));
  };
  std::vector<double> volume(n, 0.0);
  for (std::size_t i = 0; i < g.size(); ++i) add_sphere_volume(volume, bin_, g.y[i], g.d[i]);
  for (std::size_t b = 0; b < n; ++b) conc_sum_[b] += volume[b] / cell;
  if (const FluidForces* fluid = world.fluid()) {
    for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
      mom_sum_[bin_of(g.y[i])] += g.m[i] * fluid->accel(g, *world.wind(), i).drag_x / cell;
    }
  }
  h0_sum_ += world.h0();
  ++profile_samples_;
}

SaturatedFlux Recorder::saturated_flux() const {
  SaturatedFlux r;
  std::vector<double> q;
  for (const Sample& s : samples_) {
    if (s.t < window_start_) continue;
    if (q.empty()) r.t_start = s.t;
    r.t_end = s.t;
    q.push_back(s.q_tilde);
  }
  r.samples = static_cast<int>(q.size());
  const BlockAverage b = block_average(q, blocks_);
  r.mean = b.mean;
  r.error = b.error;
  r.blocks = b.blocks;
  return r;
}

BlockAverage block_average(const std::vector<double>& q, int blocks) {
  BlockAverage r;
  if (q.empty()) return r;
  double sum = 0;
  for (double v : q) sum += v;
  r.mean = sum / static_cast<double>(q.size());
  const int nb = std::min<int>(blocks, static_cast<int>(q.size()));
  r.blocks = nb;
  if (nb < 2) return r;
  const std::size_t per = q.size() / static_cast<std::size_t>(nb);
  double ss = 0;
  for (int b = 0; b < nb; ++b) {
    double bs = 0;
    for (std::size_t k = 0; k < per; ++k) bs += q[b * per + k];
    const double dev = bs / static_cast<double>(per) - r.mean;
    ss += dev * dev;
  }
  r.error = std::sqrt(ss / (nb * (nb - 1.0)));
  return r;
}

std::optional<double> settling_time(const std::vector<Sample>& samples, double stop_flux) {
  if (samples.empty() || !flux_stopped(samples.back(), stop_flux)) return std::nullopt;
  std::size_t k = samples.size() - 1;
  while (k > 0 && flux_stopped(samples[k - 1], stop_flux)) --k;
  return samples[k].t;
}

std::optional<double> Recorder::settling_time() const {
  return saltation::settling_time(samples_, stop_flux_);
}

bool Recorder::settled_for(double window) const {
  const auto ts = settling_time();
  return ts && samples_.back().t - *ts >= window;
}

Profiles Recorder::profiles() const {
  Profiles p;
  p.samples = profile_samples_;
  if (profile_samples_ == 0) return p;
  const double inv = 1.0 / profile_samples_;
  p.h0_mean = h0_sum_ * inv;
  for (std::size_t b = 0; b < u_sum_.size(); ++b) {
    p.y.push_back((static_cast<double>(b) + 0.5) * bin_);
    p.u.push_back(u_sum_[b] * inv);
    p.u_log.push_back(ulog_sum_[b] * inv);
    p.u_tau.push_back(utau_sum_[b] * inv);
    p.concentration.push_back(conc_sum_[b] * inv);
    p.momentum.push_back(mom_sum_[b] * inv);
  }
  return p;
}

template <class Self, class Archive>
void Recorder::transfer(Self& self, Archive& ar) {
  ar(self.window_start_, self.samples_, self.profile_samples_, self.h0_sum_, self.u_sum_,
     self.ulog_sum_, self.utau_sum_, self.conc_sum_, self.mom_sum_);
}

void Recorder::save(StateWriter& out) const {
  transfer(*this, out);
}
void Recorder::load(StateReader& in) {
  transfer(*this, in);
}

}  // namespace saltation
