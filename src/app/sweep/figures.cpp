#include "app/sweep/figures.h"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "app/plot/plot.h"
#include "app/sweep/profile_figures.h"
#include "core/errors.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

using plot::Figure;
using plot::Marker;
using plot::Panel;
using plot::Series;

// ---------------------------------------------------------------------------------------------
// results.csv

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

const std::string& results_header() {
  static const std::string kHeader =
      "branch,theta,seed,status,sustained,flowing_fraction,q_tilde,error,window_start,window_end,"
      "settled,settling_time,"
      "t_target,q_tilde_at_target,airborne_at_target,t_end,steps,wall_seconds,particle_steps_per_"
      "second,"
      "N,width,perturbations,run,lifetime,lifetime_censored,live_q_tilde,live_error,live_seconds,"
      "airborne_mean,commit,build_type";
  return kHeader;
}

void write_results(const std::string& path, const std::vector<ResultRow>& rows) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << results_header() << '\n';
    for (const ResultRow& r : rows) {
      out << r.branch << ',' << format_double(r.theta) << ',' << r.seed << ',' << r.status << ','
          << (r.sustained ? "true" : "false") << ',' << format_double(r.flowing_fraction) << ','
          << format_double(r.q_tilde) << ',' << format_double(r.error) << ','
          << format_double(r.window_start) << ',' << format_double(r.window_end) << ','
          << (r.settled ? "true" : "false") << ',' << format_double(r.settling_time) << ','
          << format_double(r.t_target) << ',' << format_double(r.q_tilde_at_target) << ','
          << r.airborne_at_target << ',' << format_double(r.t_end) << ',' << r.steps << ','
          << format_double(r.wall_seconds) << ',' << format_double(r.particle_steps_per_second)
          << ',' << r.n_grains << ',' << format_double(r.width) << ',' << r.perturbations << ','
          << r.run << ',' << format_double(r.lifetime) << ','
          << (r.lifetime_censored ? "true" : "false") << ',' << format_double(r.live_q_tilde) << ','
          << format_double(r.live_error) << ',' << format_double(r.live_seconds) << ','
          << format_double(r.airborne_mean) << ',' << r.commit << ',' << r.build_type << '\n';
    }
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double to_double(const std::string& s, const std::string& at) {
  if (s.empty() || s == "nan") return kNaN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') throw std::runtime_error(at + ": not a number: " + s);
  return v;
}

bool to_bool(const std::string& s, const std::string& at) {
  if (s == "true" || s == "1") return true;
  if (s == "false" || s == "0") return false;
  throw std::runtime_error(at + ": expected true or false: " + s);
}

}  // namespace

std::vector<ResultRow> read_results(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read (run `saltation merge` first)");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty");
  const std::vector<std::string> header = split(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* need : {"branch", "theta", "seed", "q_tilde"})
    if (!col.count(need)) throw std::runtime_error(path + ": no column " + need);
  std::vector<ResultRow> rows;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    const std::string at = path + ":" + std::to_string(lineno);
    auto get = [&](const char* name) -> std::string {
      const auto it = col.find(name);
      return it == col.end() || it->second >= cells.size() ? std::string() : cells[it->second];
    };
    auto num = [&](const char* name, double fallback) {
      const std::string s = get(name);
      return s.empty() ? fallback : to_double(s, at + ": " + name);
    };
    ResultRow r;
    r.branch = get("branch");
    r.theta = num("theta", kNaN);
    r.seed = static_cast<std::uint64_t>(num("seed", 0));
    r.status = get("status").empty() ? "ok" : get("status");
    r.q_tilde = num("q_tilde", kNaN);
    r.error = num("error", 0);
    r.window_start = num("window_start", 0);
    r.window_end = num("window_end", 0);
    r.settled = get("settled").empty() ? false : to_bool(get("settled"), at + ": settled");
    r.flowing_fraction = num("flowing_fraction", kNaN);
    r.sustained = get("sustained").empty() ? (r.status == "ok" && !r.settled)
                                           : to_bool(get("sustained"), at + ": sustained");
    r.settling_time = num("settling_time", kNaN);
    r.t_target = num("t_target", 0);
    r.q_tilde_at_target = num("q_tilde_at_target", kNaN);
    r.airborne_at_target = static_cast<int>(num("airborne_at_target", -1));
    r.t_end = num("t_end", 0);
    r.steps = static_cast<long>(num("steps", 0));
    r.wall_seconds = num("wall_seconds", 0);
    r.particle_steps_per_second = num("particle_steps_per_second", 0);
    r.n_grains = static_cast<int>(num("N", 0));
    r.width = num("width", 0);
    r.perturbations = static_cast<int>(num("perturbations", 0));
    r.run = get("run");
    r.lifetime = num("lifetime", kNaN);
    r.lifetime_censored = !get("lifetime_censored").empty() &&
                          to_bool(get("lifetime_censored"), at + ": lifetime_censored");
    r.live_q_tilde = num("live_q_tilde", kNaN);
    r.live_error = num("live_error", kNaN);
    r.live_seconds = num("live_seconds", 0);
    r.airborne_mean = num("airborne_mean", kNaN);
    r.commit = get("commit");
    r.build_type = get("build_type");
    if (r.branch.empty() || !std::isfinite(r.theta))
      throw std::runtime_error(at + ": needs a branch and a theta");
    rows.push_back(std::move(r));
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Figures.

namespace {

struct BranchStyle {
  plot::Color color;
  Marker marker;
};

BranchStyle style(const std::string& branch) {
  if (branch == "trigger") return {{200, 35, 35, 255}, Marker::kCircle};
  if (branch == "perturbation") return {{25, 140, 45, 255}, Marker::kTriangle};
  if (branch == "lift") return {{35, 75, 205, 255}, Marker::kSquare};
  if (branch == "down") return {{135, 55, 165, 255}, Marker::kDiamond};
  return {{90, 90, 90, 255}, Marker::kCircle};
}

int branch_rank(const std::string& b) {
  static const std::vector<std::string> kOrder = {"trigger", "perturbation", "lift", "down"};
  const auto it = std::find(kOrder.begin(), kOrder.end(), b);
  return it == kOrder.end() ? static_cast<int>(kOrder.size())
                            : static_cast<int>(it - kOrder.begin());
}

std::string branch_title(const std::string& b) {
  if (b == "trigger") return "trigger only";
  if (b == "perturbation") return "perturbation";
  if (b == "lift") return "lift";
  if (b == "down") return "down (from saltation)";
  if (b == "restart") return "restart (one perturbation of a bed at rest)";
  return b;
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

// Error bars a fit can weigh by: the points' own, or where one is missing, the median relative
// error of the others (all equal relative weights when none has one).
std::vector<double> weights(const std::vector<double>& y, const std::vector<double>& err) {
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

struct Fits {
  std::map<std::string, FitResult> flux, settling;
};

nlohmann::json fit_json(const FitResult& f, int points) {
  nlohmann::json j;
  j["ok"] = f.ok;
  j["points"] = points;
  if (!f.message.empty()) j["message"] = f.message;
  if (f.p.size() > 0) {
    for (std::size_t k = 0; k < f.names.size(); ++k)
      j["parameters"][f.names[k]] = {
          {"value", f.p(static_cast<Eigen::Index>(k))},
          {"uncertainty", f.sigma.size() > 0 ? f.sigma(static_cast<Eigen::Index>(k)) : kNaN}};
    j["chi2"] = f.chi2;
    j["dof"] = f.dof;
    j["iterations"] = f.iterations;
    if (f.cov.size() > 0) {
      nlohmann::json cov = nlohmann::json::array();
      for (Eigen::Index a = 0; a < f.cov.rows(); ++a) {
        nlohmann::json row = nlohmann::json::array();
        for (Eigen::Index b = 0; b < f.cov.cols(); ++b) row.push_back(f.cov(a, b));
        cov.push_back(row);
      }
      j["covariance"] = cov;
    }
  }
  return j;
}

std::vector<double> read_column_pair(const fs::path& csv, const std::string& xname,
                                     const std::string& yname, std::vector<double>& ys) {
  std::ifstream in(csv);
  std::string line;
  std::vector<double> xs;
  ys.clear();
  if (!std::getline(in, line)) return xs;
  const auto header = split(line);
  const auto xi = std::find(header.begin(), header.end(), xname) - header.begin();
  const auto yi = std::find(header.begin(), header.end(), yname) - header.begin();
  if (xi >= static_cast<long>(header.size()) || yi >= static_cast<long>(header.size())) return xs;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (static_cast<long>(cells.size()) <= std::max(xi, yi)) continue;
    xs.push_back(std::strtod(cells[xi].c_str(), nullptr));
    ys.push_back(std::strtod(cells[yi].c_str(), nullptr));
  }
  return xs;
}

std::string theta_text(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", t);
  return buf;
}

void note(const FigureOptions& o, const std::string& msg) {
  if (!o.quiet) std::fprintf(stderr, "saltation figures: %s\n", msg.c_str());
}

void save_png(Figure fig, const fs::path& path, const FigureOptions& o) {
  if (!o.png) return;
  // Room for the captions under single panels.
  if (fig.panels.size() == 1) fig.panel_height += 25 * static_cast<int>(fig.panels[0].notes.size());
  const std::string err = plot::write_png(fig, path.string());
  if (!err.empty()) note(o, path.filename().string() + ": " + err);
}

// Fig. 3a/b: saturated flux against theta, per branch.
Panel flux_panel(const std::vector<Cell>& cells, const Fits& fits, double lo, double hi,
                 const std::string& title) {
  Panel p;
  p.title = title;
  p.x.label = "Shields number θ";
  p.y.label = "saturated flux q̃";
  p.y.min = 0;
  p.x.min = std::isfinite(lo) ? lo : 0.0;
  if (std::isfinite(hi)) p.x.max = hi;
  std::set<std::string> seen;
  std::vector<std::string> order;
  for (const Cell& c : cells)
    if (seen.insert(c.branch).second) order.push_back(c.branch);
  for (const std::string& b : order) {
    const BranchStyle st = style(b);
    Series kept, stopped;
    kept.label = branch_title(b);
    kept.color = stopped.color = st.color;
    kept.marker = stopped.marker = st.marker;
    stopped.hollow = true;
    for (const Cell& c : cells) {
      if (c.branch != b) continue;
      if (std::isfinite(lo) && c.theta < lo) continue;
      if (std::isfinite(hi) && c.theta > hi) continue;
      if (c.sustained > 0) {
        kept.x.push_back(c.theta);
        kept.y.push_back(c.q_mean);
        kept.yerr.push_back(c.q_err);
      }
      if (c.sustained < c.runs - c.failed) {
        stopped.x.push_back(c.theta);
        stopped.y.push_back(0);
      }
    }
    if (!kept.x.empty()) p.series.push_back(kept);
    if (!stopped.x.empty()) p.series.push_back(stopped);
    const auto f = fits.flux.find(b);
    if (f != fits.flux.end() && f->second.ok) {
      const Eigen::VectorXd& q = f->second.p;
      Series curve;
      curve.color = st.color;
      curve.marker = Marker::kNone;
      curve.line_width = 2.2;
      curve.sets_range = false;
      double tmax = 0;
      for (const Cell& c : cells)
        if (c.branch == b) tmax = std::max(tmax, c.theta);
      const double t0 = std::max(q(2), 1e-9);
      for (int k = 0; k <= 200; ++k) {
        const double t = t0 + (tmax - t0) * k / 200.0;
        curve.x.push_back(t);
        curve.y.push_back(flux_law(t, q(0), q(1), q(2)));
      }
      p.series.push_back(curve);
      const auto& s = f->second.sigma;
      p.notes.push_back(b + " fit: q̃₀ = " + format_plus_minus(q(0), s(0)) + ", A = " +
                        format_plus_minus(q(1), s(1)) + ", θc = " + format_plus_minus(q(2), s(2)));
    }
  }
  bool any_stopped = false;
  for (const Series& s : p.series) any_stopped |= s.hollow;
  if (!p.notes.empty())
    p.notes.insert(p.notes.begin(),
                   "Lines: fits of q̃ = q̃₀ + A (θ − θc) θ½ to the sustained runs of each branch:");
  if (any_stopped)
    p.notes.insert(p.notes.begin(),
                   "Open markers at q̃ = 0: runs whose flux stopped.  Error bars: standard error "
                   "over seeds (or block averages).");
  return p;
}

}  // namespace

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
    f = fit_flux(x, y, weights(y, e));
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
  const std::vector<double> w = weights(y, e);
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

std::string format_plus_minus(double v, double e) {
  char buf[96];
  if (!std::isfinite(e) || e <= 0) {
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
  }
  const int decimals = std::clamp(1 - static_cast<int>(std::floor(std::log10(e))), 0, 12);
  std::snprintf(buf, sizeof buf, "%.*f ± %.*f", decimals, v, decimals, e);
  return buf;
}

bool holds_committed_files(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  const std::string cmd = "git -C '" + dir + "' ls-files -- . 2>/dev/null";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return false;
  char buf[256];
  const bool any = std::fgets(buf, sizeof buf, pipe) != nullptr;
  ::pclose(pipe);
  return any;
}

FigureOptions figure_options(const std::string& dir) {
  FigureOptions o;
  const fs::path path = fs::path(dir) / "sweep.json";
  std::ifstream in(path);
  if (!in) return o;
  try {
    nlohmann::json j;
    in >> j;
    if (j.contains("fig2"))
      for (const auto& e : j["fig2"])
        o.fig2.push_back({e.at("branch").get<std::string>(), e.at("theta").get<double>(),
                          e.at("seed").get<std::uint64_t>()});
    if (j.contains("zoom") && j["zoom"].is_array() && j["zoom"].size() == 2) {
      o.zoom_min = j["zoom"][0].get<double>();
      o.zoom_max = j["zoom"][1].get<double>();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation figures: %s: %s (ignored)\n", path.c_str(), e.what());
  }
  return o;
}

int make_figures(const std::string& dir, const FigureOptions& o) {
  std::vector<ResultRow> rows;
  try {
    rows = read_results((fs::path(dir) / "results.csv").string());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation figures: %s\n", e.what());
    return exit_status(e);
  }
  const fs::path out = o.out.empty() ? fs::path(dir) / "figures" : fs::path(o.out);
  fs::create_directories(out);
  const std::vector<Cell> cells = aggregate(rows);
  std::vector<std::string> branches;
  for (const Cell& c : cells)
    if (std::find(branches.begin(), branches.end(), c.branch) == branches.end())
      branches.push_back(c.branch);

  // Points behind Fig. 3: one row per branch and theta.
  {
    std::ofstream csv(out / "fig3.csv");
    csv << "branch,theta,runs,sustained,settled,failed,q_tilde_mean,q_tilde_error,settling_runs,"
           "settling_time_mean,settling_time_error,settling_complete\n";
    for (const Cell& c : cells)
      csv << c.branch << ',' << format_double(c.theta) << ',' << c.runs << ',' << c.sustained << ','
          << c.settled << ',' << c.failed << ',' << format_double(c.q_mean) << ','
          << format_double(c.q_err) << ',' << c.ts_runs << ',' << format_double(c.ts_mean) << ','
          << format_double(c.ts_err) << ',' << (c.ts_complete() ? "true" : "false") << '\n';
  }

  // Fits.
  Fits fits;
  nlohmann::json fj;
  std::ofstream fcsv(out / "fits.csv");
  fcsv << "figure,branch,parameter,value,uncertainty,chi2,dof,points,ok,message\n";
  auto fit_rows = [&](const std::string& fig, const std::string& b, const FitResult& f,
                      int points) {
    if (f.p.size() == 0) {
      fcsv << fig << ',' << b << ",,,,,," << points << ",false," << f.message << '\n';
      return;
    }
    for (std::size_t k = 0; k < f.names.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      fcsv << fig << ',' << b << ',' << f.names[k] << ',' << format_double(f.p(i)) << ','
           << format_double(f.sigma.size() > 0 ? f.sigma(i) : kNaN) << ',' << format_double(f.chi2)
           << ',' << f.dof << ',' << points << ',' << (f.ok ? "true" : "false") << ',' << f.message
           << '\n';
    }
  };
  for (const std::string& b : branches) {
    int points = 0;
    const FitResult f = fit_branch_flux(cells, b, &points);
    fits.flux[b] = f;
    fj["fig3a"][b] = fit_json(f, points);
    fj["fig3a"][b]["jump_at_onset"] = jump_json(jump_at_onset(cells, b));
    fit_rows("fig3a", b, f, points);
  }
  for (const std::string& b : branches) {
    if (b != "trigger" && b != "down") continue;  // only these settle for good
    std::vector<double> x, y, e;
    for (const Cell& c : cells)
      // Only where every run settled: a mean that leaves out the runs still going at the end
      // is biased low, most of all near theta_c where the law diverges.
      if (c.branch == b && c.ts_complete() && c.ts_mean > 0)
        x.push_back(c.theta), y.push_back(c.ts_mean), e.push_back(c.ts_err);
    FitResult f;
    f.names = {"t0", "theta_c", "p"};
    if (x.size() >= 4)
      f = fit_settling(x, y, weights(y, e));
    else
      f.message = "needs 4 or more theta values at which every run settled (has " +
                  std::to_string(x.size()) + ")";
    fits.settling[b] = f;
    fj["fig3c"][b] = fit_json(f, static_cast<int>(x.size()));
    fit_rows("fig3c", b, f, static_cast<int>(x.size()));
  }
  // Fig. 3c from the lifetimes (every branch that has them): the settling law as the mean
  // lifetime, fitted to every run with censoring (app/analysis/lifetime.h).
  std::map<std::string, LifetimeLawFit> lifetime_fits;
  for (const std::string& b : branches) {
    std::vector<ThetaLifetimes> data;
    for (const ResultRow& r : rows)
      if (r.branch == b && r.status == "ok" && std::isfinite(r.lifetime)) {
        if (data.empty() || data.back().theta != r.theta) {
          auto it = std::find_if(data.begin(), data.end(),
                                 [&](const ThetaLifetimes& d) { return d.theta == r.theta; });
          if (it == data.end()) data.push_back({r.theta, {}});
        }
        std::find_if(data.begin(), data.end(), [&](const ThetaLifetimes& d) {
          return d.theta == r.theta;
        })->lifetimes.push_back({r.lifetime, r.lifetime_censored});
      }
    if (data.empty()) continue;
    const LifetimeLawFit f = fit_lifetime_law(data);
    lifetime_fits[b] = f;
    auto num = [](double v) {
      return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json("inf");
    };
    nlohmann::json j = {{"ok", f.ok},
                        {"runs", f.runs},
                        {"deaths", f.deaths},
                        {"thetas", f.thetas},
                        {"method",
                         "tau(theta) = t0 [theta / (theta_c - theta)]^p as the mean of exponential "
                         "lifetimes, maximum likelihood over every run with censoring; 95% "
                         "profile-likelihood intervals; theta_c bounded below only by the highest "
                         "theta with a death"}};
    if (!f.message.empty()) j["message"] = f.message;
    if (f.ok) {
      j["t0"] = f.t0;
      j["theta_c"] = {{"value", f.theta_c},
                      {"interval_95", {num(f.theta_c_lo), num(f.theta_c_hi)}}};
      j["p"] = {{"value", f.p}, {"interval_95", {num(f.p_lo), num(f.p_hi)}}};
      j["log_likelihood"] = f.log_likelihood;
    }
    fj["fig3c_lifetimes"][b] = j;
    if (f.ok) {
      fcsv << "fig3c_lifetimes," << b << ",t0," << format_double(f.t0) << ",,,," << f.thetas
           << ",true,\n";
      fcsv << "fig3c_lifetimes," << b << ",theta_c," << format_double(f.theta_c) << ",95% ["
           << format_double(f.theta_c_lo) << " " << format_double(f.theta_c_hi) << "],,,"
           << f.thetas << ",true,\n";
      fcsv << "fig3c_lifetimes," << b << ",p," << format_double(f.p) << ",95% ["
           << format_double(f.p_lo) << " " << format_double(f.p_hi) << "],,," << f.thetas
           << ",true,\n";
    } else {
      fcsv << "fig3c_lifetimes," << b << ",,,,,," << f.thetas << ",false," << f.message << '\n';
    }
  }
  // Thresholds straight from the runs.
  for (const std::string& b : branches) {
    const Thresholds t = thresholds(cells, b);
    fj["thresholds"][b] = {
        {"highest_theta_with_a_stopped_run", t.highest_stopped},
        {"lowest_theta_with_a_sustained_run", t.lowest_sustained},
        {"lowest_theta_above_which_every_run_is_sustained", t.lowest_all_sustained},
        {"highest_theta_below_the_lowest_sustained_at_which_every_run_stopped",
         t.highest_all_stopped}};
  }
  // Figs. 4 and 5 (height profiles of the sustained trigger runs) and the Bagnold focus.
  make_profile_figures(dir, rows, o, out.string(), fj, fcsv);
  fj["runs"] = rows.size();
  fj["uncertainties"] = "1 sigma from the covariance (J^T W J)^-1 scaled by chi2/dof";
  std::ofstream(out / "fits.json") << fj.dump(2) << '\n';

  // Fig. 3a: everything; Fig. 3b: around the onset.
  {
    Figure fig;
    fig.panels.push_back(
        flux_panel(cells, fits, kNaN, kNaN, "Fig. 3a: saturated flux against the Shields number"));
    save_png(fig, out / "fig3a.png", o);
  }
  {
    double lo = o.zoom_min, hi = o.zoom_max;
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      // The band where some branch keeps going and another stops, with a margin on each side.
      double band_lo = kNaN, band_hi = kNaN;
      for (const std::string& b : branches) {
        const auto& t = fj["thresholds"][b];
        const double s = t["lowest_theta_with_a_sustained_run"].is_number()
                             ? t["lowest_theta_with_a_sustained_run"].get<double>()
                             : kNaN;
        const double h = t["highest_theta_with_a_stopped_run"].is_number()
                             ? t["highest_theta_with_a_stopped_run"].get<double>()
                             : kNaN;
        if (std::isfinite(s)) band_lo = std::isfinite(band_lo) ? std::min(band_lo, s) : s;
        if (std::isfinite(h)) band_hi = std::isfinite(band_hi) ? std::max(band_hi, h) : h;
      }
      // Widen to the next theta of the grid on each side.
      if (std::isfinite(band_lo) || std::isfinite(band_hi)) {
        const double a = std::isfinite(band_lo) ? band_lo : band_hi,
                     b = std::isfinite(band_hi) ? band_hi : band_lo;
        std::vector<double> grid;
        for (const Cell& c : cells) grid.push_back(c.theta);
        std::sort(grid.begin(), grid.end());
        grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
        const auto ia = std::lower_bound(grid.begin(), grid.end(), std::min(a, b)) - grid.begin();
        const auto ib = std::upper_bound(grid.begin(), grid.end(), std::max(a, b)) - grid.begin();
        const double g0 = grid[static_cast<std::size_t>(std::max<long>(0, ia - 1))];
        const double g1 =
            grid[static_cast<std::size_t>(std::min<long>(static_cast<long>(grid.size()) - 1, ib))];
        const double m = 0.08 * std::max(g1 - g0, 1e-3 * g1);
        lo = std::max(0.0, g0 - m), hi = g1 + m;
      }
    }
    Figure fig;
    fig.panels.push_back(flux_panel(cells, fits, lo, hi, "Fig. 3b: the onset (metastable band)"));
    save_png(fig, out / "fig3b.png", o);
  }
  // Fig. 3c: settling times.
  {
    Panel p;
    p.title = "Fig. 3c: mean time for the flux to stop";
    p.x.label = "Shields number θ";
    p.y.label = "mean settling time (s)";
    bool censored = false;  // some theta with runs still going at the end
    p.y.min = 0;
    p.legend_right = false;
    for (const std::string& b : branches) {
      if (b != "trigger" && b != "down") continue;
      const BranchStyle st = style(b);
      Series s, partial;
      s.label = branch_title(b);
      s.color = partial.color = st.color;
      s.marker = partial.marker = st.marker;
      partial.hollow = true;
      for (const Cell& c : cells) {
        if (c.branch != b || c.ts_runs == 0) continue;
        Series& into = c.ts_complete() ? s : partial;
        into.x.push_back(c.theta), into.y.push_back(c.ts_mean), into.yerr.push_back(c.ts_err);
      }
      if (s.x.empty() && partial.x.empty()) continue;
      if (s.x.empty()) std::swap(s.label, partial.label);
      if (!s.x.empty()) p.series.push_back(s);
      if (!partial.x.empty()) {
        p.series.push_back(partial);
        censored = true;
      }
      if (s.x.empty()) continue;
      const auto f = fits.settling.find(b);
      if (f != fits.settling.end() && f->second.ok) {
        const Eigen::VectorXd& q = f->second.p;
        Series curve;
        curve.color = st.color;
        curve.marker = Marker::kNone;
        curve.line_width = 2.2;
        curve.dash = 9;
        curve.sets_range = false;
        const double t0 = *std::min_element(s.x.begin(), s.x.end()) * 0.8;
        for (int k = 0; k <= 300; ++k) {
          const double t = t0 + (q(1) - t0) * (1 - std::pow(1 - k / 300.0, 3)) * 0.999;
          curve.x.push_back(t);
          curve.y.push_back(settling_law(t, q(0), q(1), q(2)));
        }
        p.series.push_back(curve);
        const auto& sg = f->second.sigma;
        p.notes.push_back(b + " fit: t0 = " + format_plus_minus(q(0), sg(0)) +
                          " s, θc = " + format_plus_minus(q(1), sg(1)) +
                          ", p = " + format_plus_minus(q(2), sg(2)));
      }
    }
    if (!p.notes.empty())
      p.notes.insert(p.notes.begin(),
                     "Dashed: fits of t_s = t0 [θ / (θc − θ)]^p to the mean settling times:");
    if (censored)
      p.notes.push_back(
          "Open markers: some runs were still going at the end; the mean of those "
          "that settled is a lower bound, left out of the fit.");
    if (p.notes.empty() && p.series.empty()) p.notes.push_back("no run settled");
    Figure fig;
    fig.panels.push_back(p);
    save_png(fig, out / "fig3c.png", o);
  }

  // Fig. 3c from the lifetimes: tau per theta with its 95% interval, and the fitted law.
  if (!lifetime_fits.empty()) {
    Panel p;
    p.title = "Fig. 3c: lifetime of saltation against the Shields number";
    p.x.label = "Shields number θ";
    p.y.label = "lifetime [s] (exponential, 95% interval)";
    p.y.log = true;
    std::size_t k = 0;
    bool open_any = false;
    for (const auto& [b, f] : lifetime_fits) {
      const BranchStyle st = style(b);
      Series mid, open;
      mid.label = branch_title(b);
      mid.color = open.color = st.color;
      mid.marker = open.marker = st.marker;
      open.hollow = true;
      for (const Cell& c : cells) {
        if (c.branch != b || c.lifetimes.runs == 0) continue;
        const Survival& sv = c.lifetimes;
        if (std::isfinite(sv.tau)) {
          mid.x.push_back(c.theta);
          mid.y.push_back(std::max(sv.tau, 1e-3));
          Series bar;
          bar.color = st.color;
          bar.marker = Marker::kNone;
          bar.line_width = 1.5;
          bar.x = {c.theta, c.theta};
          bar.y = {std::max(sv.tau_lo, 1e-3), std::isfinite(sv.tau_hi) ? sv.tau_hi : 10 * sv.tau};
          p.series.push_back(bar);
        } else {
          open.x.push_back(c.theta);
          open.y.push_back(sv.tau_lo);
        }
      }
      if (mid.x.empty()) std::swap(mid.label, open.label);
      if (!mid.x.empty()) p.series.push_back(mid);
      if (!open.x.empty()) p.series.push_back(open), open_any = true;
      if (f.ok) {
        Series curve;
        curve.color = st.color;
        curve.marker = Marker::kNone;
        curve.line_width = 2.2;
        curve.dash = 9;
        curve.sets_range = false;
        double lo = f.theta_c;
        for (const Cell& c : cells)
          if (c.branch == b) lo = std::min(lo, c.theta);
        for (int i = 0; i <= 300; ++i) {
          const double t = lo + (f.theta_c - lo) * (1 - std::pow(1 - i / 300.0, 3)) * 0.995;
          curve.x.push_back(t);
          curve.y.push_back(f.t0 * std::pow(t / (f.theta_c - t), f.p));
        }
        p.series.push_back(curve);
        auto bound = [](const char* format, double v) {
          char buf[32];
          if (!std::isfinite(v)) return std::string("open");
          std::snprintf(buf, sizeof buf, format, v);
          return std::string(buf);
        };
        p.notes.push_back(b + ": t0 = " + bound("%.3g", f.t0) + " s, θc = " +
                          bound("%.4g", f.theta_c) + " (95%: " + bound("%.4g", f.theta_c_lo) +
                          " to " + bound("%.4g", f.theta_c_hi) + "), p = " + bound("%.2f", f.p) +
                          " (95%: " + bound("%.2f", f.p_lo) + " to " + bound("%.2f", f.p_hi) + ")");
      } else {
        p.notes.push_back(b + ": no fit (" + f.message + ")");
      }
      ++k;
    }
    p.notes.insert(
        p.notes.begin(),
        "Dashed: lifetime = t0 [θ / (θc − θ)]^p fitted to every run's lifetime with censoring:");
    if (open_any)
      p.notes.push_back(
          "Open markers: no run died within the cap; the lifetime is above the "
          "marker (95%).");
    Figure fig;
    fig.panels.push_back(p);
    fig.panel_height += 25 * static_cast<int>(p.notes.size());
    save_png(fig, out / "fig3c_lifetimes.png", o);
  }

  // Fig. 2: flux series of chosen runs.
  {
    std::vector<const ResultRow*> picks;
    auto find = [&](const std::string& b, double t, std::uint64_t s) -> const ResultRow* {
      for (const ResultRow& r : rows)
        if (r.branch == b && r.theta == t && r.seed == s) return &r;
      return nullptr;
    };
    for (const Fig2Pick& k : o.fig2) {
      if (const ResultRow* r = find(k.branch, k.theta, k.seed))
        picks.push_back(r);
      else
        note(o, "fig2: no run " + k.branch + " theta " + theta_text(k.theta) + " seed " +
                    std::to_string(k.seed));
    }
    if (o.fig2.empty()) {
      // Near the onset of the first branch: the highest theta where a run stopped (the one that
      // took longest) and the lowest theta where one kept going.
      const std::string b =
          branches.empty()
              ? ""
              : (std::find(branches.begin(), branches.end(), "trigger") != branches.end()
                     ? "trigger"
                     : branches.front());
      const ResultRow* stop = nullptr;
      const ResultRow* go = nullptr;
      for (const ResultRow& r : rows) {
        if (r.branch != b || r.status != "ok") continue;
        if (r.settled && (!stop || r.theta > stop->theta ||
                          (r.theta == stop->theta && r.settling_time > stop->settling_time)))
          stop = &r;
        if (r.sustained && (!go || r.theta < go->theta)) go = &r;
      }
      if (stop) picks.push_back(stop);
      if (go) picks.push_back(go);
    }
    std::ofstream csv(out / "fig2.csv");
    csv << "panel,branch,theta,seed,t,q_tilde\n";
    Figure fig;
    fig.panel_height = 430;
    int k = 0;
    for (const ResultRow* r : picks) {
      std::vector<double> q;
      const std::vector<double> t =
          read_column_pair(fs::path(dir) / r->run / "timeseries.csv", "t", "q_tilde", q);
      if (t.empty()) {
        note(o, "fig2: no time series for " + r->run);
        continue;
      }
      const char letter = static_cast<char>('a' + k++);
      for (std::size_t i = 0; i < t.size(); ++i)
        csv << letter << ',' << r->branch << ',' << format_double(r->theta) << ',' << r->seed << ','
            << format_double(t[i]) << ',' << format_double(q[i]) << '\n';
      Panel p;
      char title[256];
      // A scene's own perturbation events (fig2a.toml's at 9, 10, 11 s) run in any branch.
      std::string what = branch_title(r->branch);
      if (r->perturbations > 0 && r->branch != "perturbation")
        what = (r->branch == "trigger" ? std::string("trigger") : what) + " + " +
               std::to_string(r->perturbations) +
               (r->perturbations == 1 ? " perturbation" : " perturbations");
      std::snprintf(
          title, sizeof title, "Fig. 2%c: %s, θ = %s, seed %llu: %s", letter, what.c_str(),
          theta_text(r->theta).c_str(), static_cast<unsigned long long>(r->seed),
          r->settled
              ? ("the flux stopped at t = " + theta_text(r->settling_time + r->t_target) + " s")
                    .c_str()
              : "the flux kept going");
      p.title = title;
      p.x.label = "time t (s)";
      p.y.label = "flux q̃";
      p.x.min = 0;
      p.x.max = std::max(r->t_end, t.back());
      Series s;
      s.color = style(r->branch).color;
      s.marker = Marker::kNone;
      s.line_width = 1.6;
      s.x = t;
      s.y = q;
      p.series.push_back(s);
      if (r->t_target > 0) p.vlines.push_back({r->t_target, ""});
      fig.panels.push_back(p);
    }
    if (fig.panels.empty()) {
      note(o, "fig2: no runs to show");
    } else {
      save_png(fig, out / "fig2.png", o);
    }
  }
  if (!o.quiet)
    std::fprintf(stderr, "saltation figures: %zu runs -> %s/\n", rows.size(), out.c_str());
  return 0;
}

}  // namespace saltation::sweep
