#include "app/sweep/cells.h"

#include <algorithm>
#include <cmath>

#include "core/text.h"

namespace saltation::sweep {

namespace {

int branch_rank(const std::string& b) {
  static const std::vector<std::string> kOrder = {"trigger", "perturbation", "lift", "down"};
  const auto it = std::find(kOrder.begin(), kOrder.end(), b);
  return it == kOrder.end() ? static_cast<int>(kOrder.size())
                            : static_cast<int>(it - kOrder.begin());
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? kNaN : s / static_cast<double>(v.size());
}

double sem(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = mean(v);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
}

}  // namespace

std::vector<double> fit_weights(const std::vector<double>& y, const std::vector<double>& err) {
  std::vector<double> rel;
  for (std::size_t i = 0; i < y.size(); ++i)
    if (err[i] > 0 && std::isfinite(err[i]) && y[i] != 0) rel.push_back(err[i] / std::abs(y[i]));
  std::sort(rel.begin(), rel.end());
  const double fallback = rel.empty() ? 1.0 : rel[rel.size() / 2];
  std::vector<double> sigma(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    sigma[i] = err[i] > 0 && std::isfinite(err[i]) ? err[i] : fallback * std::abs(y[i]);
    if (!(sigma[i] > 0)) sigma[i] = 1e-12;
  }
  return sigma;
}

std::vector<Cell> aggregate(const std::vector<ResultRow>& rows) {
  std::map<std::pair<int, std::string>, std::map<double, std::vector<const ResultRow*>>> groups;
  for (const ResultRow& r : rows) groups[{branch_rank(r.branch), r.branch}][r.theta].push_back(&r);
  std::vector<Cell> cells;
  for (const auto& [key, by_theta] : groups) {
    for (const auto& [theta, list] : by_theta) {
      Cell c;
      c.branch = key.second;
      c.theta = theta;
      std::vector<double> q, qe, ts;
      std::vector<Observation> lifetimes;
      std::vector<RunLifetime> live;
      for (const ResultRow* r : list) {
        ++c.runs;
        if (r->status != "ok") {
          ++c.failed;
          continue;
        }
        if (std::isfinite(r->lifetime)) {
          lifetimes.push_back({r->lifetime, r->lifetime_censored});
          RunLifetime l;
          l.live_q = r->live_q_tilde;
          l.live_error = r->live_error;
          l.live_seconds = r->live_seconds;
          l.airborne = r->airborne_mean;
          live.push_back(l);
        }
        if (r->sustained) {
          ++c.sustained;
          q.push_back(r->q_tilde);
          qe.push_back(r->error);
        }
        if (r->settled) {
          ++c.settled;
          if (std::isfinite(r->settling_time) && r->settling_time >= 0)
            ts.push_back(r->settling_time);
        }
      }
      if (!q.empty()) {
        c.q_mean = mean(q);
        double e2 = 0;
        for (double e : qe) e2 += std::isfinite(e) ? e * e : 0;
        const double blocks = std::sqrt(e2) / static_cast<double>(q.size());
        c.q_err = q.size() >= 2 ? std::max(sem(q), blocks) : blocks;
      }
      c.lifetimes = survival(lifetimes);
      c.live = pool_live(live);
      c.ts_runs = static_cast<int>(ts.size());
      if (!ts.empty()) {
        c.ts_mean = mean(ts);
        c.ts_err = sem(ts);
      }
      cells.push_back(c);
    }
  }
  return cells;
}

FitResult fit_branch_flux(const std::vector<Cell>& cells, const std::string& branch, int* points) {
  std::vector<double> x, y, e;
  for (const Cell& c : cells)
    if (c.branch == branch && c.sustained > 0)
      x.push_back(c.theta), y.push_back(c.q_mean), e.push_back(c.q_err);
  if (points) *points = static_cast<int>(x.size());
  FitResult f;
  f.names = {"q0", "A", "theta_c"};
  if (x.size() >= 4)
    f = fit_flux(x, y, fit_weights(y, e));
  else
    f.message =
        "needs sustained runs at 4 or more theta values (has " + std::to_string(x.size()) + ")";
  return f;
}

Thresholds thresholds(const std::vector<Cell>& cells, const std::string& branch) {
  Thresholds t;
  bool all_above = true;
  for (auto it = cells.rbegin(); it != cells.rend(); ++it) {
    if (it->branch != branch) continue;
    const int valid = it->runs - it->failed;
    if (valid == 0) continue;
    if (it->sustained > 0) t.lowest_sustained = it->theta;
    if (it->sustained < valid && std::isnan(t.highest_stopped)) t.highest_stopped = it->theta;
    if (it->sustained == valid && all_above) t.lowest_all_sustained = it->theta;
    if (it->sustained < valid) all_above = false;
  }
  for (auto it = cells.rbegin(); it != cells.rend(); ++it) {
    if (it->branch != branch || it->runs - it->failed == 0 || it->sustained > 0) continue;
    if (it->theta < t.lowest_sustained) {
      t.highest_all_stopped = it->theta;
      break;
    }
  }
  return t;
}

std::vector<LivePoint> live_points(const std::vector<Cell>& cells, const std::string& branch) {
  std::vector<LivePoint> out;
  for (const Cell& c : cells)
    if (c.branch == branch && c.runs - c.failed > 0 && c.lifetimes.runs > 0)
      out.push_back({c.theta, c.live.mean, c.live.error, c.live.airborne, c.lifetimes.tau_hi,
                     c.live.runs, c.lifetimes.runs});
  return out;
}

JumpAtOnset jump_at_onset(const std::vector<Cell>& cells, const std::string& branch) {
  JumpAtOnset j;
  const Thresholds t = thresholds(cells, branch);
  j.theta_lo = t.highest_all_stopped;
  j.theta_hi = t.lowest_sustained;
  if (!std::isfinite(j.theta_hi)) {
    j.message = "no sustained run";
    return j;
  }
  if (!std::isfinite(j.theta_lo)) {
    j.message = "no theta below the lowest sustained one at which every run stopped";
    return j;
  }
  // The law near the onset only (up to kOnsetRegion times its upper end, and at least the 3
  // lowest sustained theta): far above it, where the flux is large, the fit would set q~0 by
  // how well (theta - theta_c) theta^1/2 follows the points there.
  std::vector<double> x, y, e;
  for (const Cell& c : cells)
    if (c.branch == branch && c.sustained > 0 &&
        (c.theta <= kOnsetRegion * j.theta_hi || x.size() < 3))
      x.push_back(c.theta), y.push_back(c.q_mean), e.push_back(c.q_err);
  j.points = static_cast<int>(x.size());
  if (x.size() < 3) {
    j.message =
        "needs sustained runs at 3 or more theta values (has " + std::to_string(x.size()) + ")";
    return j;
  }
  const std::vector<double> w = fit_weights(y, e);
  j.lo = fit_flux_at(x, y, w, j.theta_lo);
  j.hi = fit_flux_at(x, y, w, j.theta_hi);
  j.ok = j.lo.ok && j.hi.ok;
  if (!j.ok) j.message = j.lo.ok ? j.hi.message : j.lo.message;
  if (j.ok && j.lo.sigma(0) > 0) j.sigmas = j.lo.p(0) / j.lo.sigma(0);
  return j;
}

std::string jump_at_onset_verdict(const JumpAtOnset& j) {
  return "retired extrapolation, not an estimate of the jump: " + jump_at_onset_reading(j);
}

std::string jump_at_onset_reading(const JumpAtOnset& j) {
  if (!j.ok) return "no estimate: " + j.message;
  if (!std::isfinite(j.sigmas)) return "no estimate: too few points for an uncertainty";
  const std::string q = format_plus_minus(j.lo.p(0), j.lo.sigma(0));
  char n[32];
  std::snprintf(n, sizeof n, "%.1f", std::abs(j.sigmas));
  if (j.sigmas >= 2) return std::string("a jump: q~0 >= ") + q + " (" + n + " σ)";
  if (j.sigmas > -2) return "no jump resolved: q~0 = " + q + " at the lower end of the onset";
  return "q~0 < 0 at the onset (" + std::string(n) + " σ): the law does not describe the points";
}

nlohmann::json jump_json(const JumpAtOnset& j) {
  auto fit = [](const FitResult& f, double theta_c) {
    nlohmann::json o;
    o["theta_c"] = theta_c;
    o["ok"] = f.ok;
    if (f.ok) {
      o["q0"] = {{"value", f.p(0)}, {"uncertainty", f.sigma(0)}};
      o["A"] = {{"value", f.p(1)}, {"uncertainty", f.sigma(1)}};
      o["chi2"] = f.chi2;
      o["dof"] = f.dof;
    }
    return o;
  };
  nlohmann::json o;
  o["ok"] = j.ok;
  if (!j.message.empty()) o["message"] = j.message;
  o["theta_c_bracket"] = {j.theta_lo, j.theta_hi};
  o["points"] = j.points;
  if (j.ok) {
    o["at_lower_end"] = fit(j.lo, j.theta_lo);
    o["at_upper_end"] = fit(j.hi, j.theta_hi);
  }
  o["q0_sigmas"] = j.sigmas;
  o["verdict"] = jump_at_onset_verdict(j);
  o["retired"] =
      "not an estimate of the jump: the law is evaluated at theta_lo where there are no data, and "
      "a continuous onset whose runs stop above its zero is called a jump (see live_onset)";
  o["method"] =
      "theta_c fixed at each end of the onset read off the runs (highest theta at which every run "
      "stopped, lowest theta with a sustained run); q~0 and A by weighted linear least squares "
      "to the sustained points up to 3 times the upper end (at least 3 points), 1 sigma from the "
      "covariance scaled by chi2/dof; the verdict reads the lower end";
  return o;
}

}  // namespace saltation::sweep
