#include "app/analysis/lifetime.h"

#include <algorithm>
#include <cmath>

namespace saltation::sweep {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// chi^2 with one degree of freedom at 95%: the profile-likelihood interval's threshold.
constexpr double kChi2One95 = 3.841458820694124;
}  // namespace

RunLifetime run_lifetime(const std::vector<Sample>& samples, double t_target, double stop_flux,
                         const LiveWindow& w) {
  RunLifetime r;
  if (samples.empty()) return r;
  const double t_end = samples.back().t;
  double live_end = t_end;
  if (const auto stop = settling_time(samples, stop_flux)) {
    r.lifetime = std::max(0.0, *stop - t_target);
    live_end = *stop - w.tail;
  } else {
    r.lifetime = t_end - t_target;
    r.censored = true;  // still alive at the end: no decay to leave out
  }
  const double live_start = t_target + w.skip;
  if (!(live_end - live_start >= w.min_length)) return r;
  // Output times are sums of the interval: compare with a tolerance far below one interval.
  const double eps = 1e-9;
  std::vector<double> q;
  double airborne = 0;
  for (const Sample& s : samples)
    if (s.t >= live_start - eps && s.t <= live_end + eps) {
      q.push_back(s.q_tilde);
      airborne += s.airborne;
    }
  if (q.empty()) return r;
  r.live_seconds = live_end - live_start;
  const int blocks = std::clamp(static_cast<int>(std::floor(r.live_seconds / w.block)), 1, 10);
  const BlockAverage b = block_average(q, blocks);
  r.live_q = b.mean;
  r.live_error = b.blocks >= 2 ? b.error : kNaN;
  r.airborne = airborne / static_cast<double>(q.size());
  return r;
}

Survival survival(const std::vector<Observation>& lifetimes, double resolution) {
  Survival s;
  s.runs = static_cast<int>(lifetimes.size());
  if (lifetimes.empty()) return s;
  for (const Observation& o : lifetimes) {
    s.exposure += std::max(o.time, resolution);
    s.deaths += !o.censored;
    s.longest = std::max(s.longest, o.time);
  }
  const double d = s.deaths, big_t = s.exposure;
  if (s.deaths == 0) {
    s.tau = kInf;
    s.tau_lo = big_t / (0.5 * kChi2One95);  // -T/tau rises to its supremum 0 as tau grows
    s.tau_hi = kInf;
  } else {
    s.tau = big_t / d;
    const double l_max = -d * std::log(s.tau) - d;
    auto excess = [&](double tau) {
      return 2 * (l_max + d * std::log(tau) + big_t / tau) - kChi2One95;
    };
    // excess is 0 - 3.84 < 0 at tau_hat and grows on each side: bisect in log tau.
    auto solve = [&](double inside, double outside) {
      for (int k = 0; k < 200; ++k) {
        const double mid = std::sqrt(inside * outside);
        (excess(mid) < 0 ? inside : outside) = mid;
      }
      return std::sqrt(inside * outside);
    };
    s.tau_lo = solve(s.tau, s.tau * 1e-9);
    s.tau_hi = solve(s.tau, s.tau * 1e9);
  }
  // Kaplan-Meier; at a tie, deaths come before censorings (the censored were at risk).
  std::vector<Observation> sorted = lifetimes;
  std::sort(sorted.begin(), sorted.end(), [](const Observation& a, const Observation& b) {
    return a.time < b.time || (a.time == b.time && !a.censored && b.censored);
  });
  double at_risk = static_cast<double>(sorted.size()), surv = 1;
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i;
    int deaths = 0;
    while (j < sorted.size() && sorted[j].time == sorted[i].time) deaths += !sorted[j++].censored;
    if (deaths > 0) {
      surv *= 1 - deaths / at_risk;
      if (surv <= 0.5 && std::isnan(s.km_median)) s.km_median = sorted[i].time;
    }
    at_risk -= static_cast<double>(j - i);
    i = j;
  }
  return s;
}

LifetimeLawFit fit_lifetime_law(const std::vector<ThetaLifetimes>& data, double resolution) {
  LifetimeLawFit f;
  double top_death = 0, top = 0;
  for (const ThetaLifetimes& d : data) {
    if (d.lifetimes.empty()) continue;
    ++f.thetas;
    top = std::max(top, d.theta);
    for (const Observation& o : d.lifetimes) {
      ++f.runs;
      if (!o.censored) ++f.deaths, top_death = std::max(top_death, d.theta);
    }
  }
  if (f.deaths < 3 || f.thetas < 3) {
    f.message = "needs 3 or more theta and deaths (has " + std::to_string(f.thetas) + " theta, " +
                std::to_string(f.deaths) + " deaths)";
    return f;
  }
  const double d_total = f.deaths;
  // The profile over t0: l(theta_c, p) at t0 = sum(t / g) / D, g = [theta / (theta_c - theta)]^p.
  auto profile = [&](double tc, double p, double* t0_out) {
    double sum_t_over_g = 0, sum_log_g = 0;
    for (const ThetaLifetimes& d : data) {
      if (d.theta >= tc)
        continue;  // tau = inf: censored runs add 0 (no death here: tc > top_death)
      const double log_g = p * std::log(d.theta / (tc - d.theta)), inv_g = std::exp(-log_g);
      for (const Observation& o : d.lifetimes) {
        sum_t_over_g += std::max(o.time, resolution) * inv_g;
        if (!o.censored) sum_log_g += log_g;
      }
    }
    const double t0 = sum_t_over_g / d_total;
    if (t0_out) *t0_out = t0;
    return -d_total * std::log(t0) - sum_log_g - d_total;
  };
  // theta_c from just above the highest death to 10 x the highest theta (log-spaced), p in
  // [0.02, 8] (log-spaced).
  const double tc_lo = top_death * (1 + 1e-6), tc_hi = 10 * std::max(top, top_death);
  const int n_tc = 400, n_p = 300;
  auto tc_at = [&](int i) { return tc_lo * std::pow(tc_hi / tc_lo, i / (n_tc - 1.0)); };
  auto p_at = [&](int j) { return 0.02 * std::pow(8 / 0.02, j / (n_p - 1.0)); };
  std::vector<double> grid(static_cast<std::size_t>(n_tc) * n_p);
  double best = -std::numeric_limits<double>::infinity();
  int bi = 0, bj = 0;
  for (int i = 0; i < n_tc; ++i)
    for (int j = 0; j < n_p; ++j) {
      const double l = profile(tc_at(i), p_at(j), nullptr);
      grid[static_cast<std::size_t>(i) * n_p + j] = l;
      if (l > best) best = l, bi = i, bj = j;
    }
  f.theta_c = tc_at(bi);
  f.p = p_at(bj);
  f.log_likelihood = profile(f.theta_c, f.p, &f.t0);
  // Profile intervals from the grid: the range of each parameter over the points within 3.84/2.
  const double cut = best - 0.5 * kChi2One95;
  int i_lo = n_tc, i_hi = -1, j_lo = n_p, j_hi = -1;
  for (int i = 0; i < n_tc; ++i)
    for (int j = 0; j < n_p; ++j)
      if (grid[static_cast<std::size_t>(i) * n_p + j] >= cut)
        i_lo = std::min(i_lo, i), i_hi = std::max(i_hi, i), j_lo = std::min(j_lo, j),
        j_hi = std::max(j_hi, j);
  f.theta_c_lo = tc_at(i_lo);
  f.theta_c_hi = i_hi == n_tc - 1 ? kInf : tc_at(i_hi);
  f.p_lo = j_lo == 0 ? 0.0 : p_at(j_lo);
  f.p_hi = j_hi == n_p - 1 ? kInf : p_at(j_hi);
  f.ok = std::isfinite(f.t0) && f.t0 > 0;
  if (!f.ok) f.message = "no finite t0";
  return f;
}

PooledFlux pool_live(const std::vector<RunLifetime>& runs) {
  PooledFlux p;
  double w = 0, wq = 0, wa = 0, w2e2 = 0;
  bool all_errors = true;
  for (const RunLifetime& r : runs) {
    if (!(r.live_seconds > 0) || !std::isfinite(r.live_q)) continue;
    ++p.runs;
    w += r.live_seconds;
    wq += r.live_seconds * r.live_q;
    wa += r.live_seconds * r.airborne;
    if (std::isfinite(r.live_error))
      w2e2 += r.live_seconds * r.live_seconds * r.live_error * r.live_error;
    else
      all_errors = false;
  }
  if (p.runs == 0) return p;
  p.seconds = w;
  p.mean = wq / w;
  p.airborne = wa / w;
  const double propagated = all_errors ? std::sqrt(w2e2) / w : kNaN;
  double scatter = kNaN;
  if (p.runs >= 2) {
    double ss = 0;
    for (const RunLifetime& r : runs) {
      if (!(r.live_seconds > 0) || !std::isfinite(r.live_q)) continue;
      const double dev = r.live_q - p.mean;
      ss += r.live_seconds * r.live_seconds * dev * dev;
    }
    scatter = std::sqrt(ss * p.runs / (p.runs - 1.0)) / w;
  }
  p.error = std::fmax(propagated, scatter);  // fmax skips a NaN
  return p;
}

}  // namespace saltation::sweep
