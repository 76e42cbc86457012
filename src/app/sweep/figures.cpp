#include "app/sweep/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "app/plot/plot.h"
#include "app/sweep/fig2.h"
#include "app/sweep/figure_common.h"
#include "app/sweep/profile_figures.h"
#include "core/errors.h"
#include "core/text.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

using plot::Figure;
using plot::Marker;
using plot::Panel;
using plot::Series;

namespace {

struct Fits {
  std::map<std::string, FitResult> flux, settling;
};

// The fitted parameters as fits.json and fits.csv (one row per parameter).
struct FitRecord {
  nlohmann::json json;
  std::ofstream csv;

  explicit FitRecord(const fs::path& csv_path) : csv(csv_path) {
    csv << "figure,branch,parameter,value,uncertainty,chi2,dof,points,ok,message\n";
  }

  void add(const std::string& fig, const std::string& b, const FitResult& f, int points) {
    json[fig][b] = fit_json(f, points);
    if (f.p.size() == 0) {
      csv << fig << ',' << b << ",,,,,," << points << ",false," << f.message << '\n';
      return;
    }
    for (std::size_t k = 0; k < f.names.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      csv << fig << ',' << b << ',' << f.names[k] << ',' << shortest(f.p(i)) << ','
          << shortest(f.sigma.size() > 0 ? f.sigma(i) : kNaN) << ',' << shortest(f.chi2) << ','
          << f.dof << ',' << points << ',' << (f.ok ? "true" : "false") << ',' << f.message << '\n';
    }
  }

  void add(const std::string& b, const LifetimeLawFit& f) {
    json["fig3c_lifetimes"][b] = lifetime_json(f);
    if (!f.ok) {
      csv << "fig3c_lifetimes," << b << ",,,,,," << f.thetas << ",false," << f.message << '\n';
      return;
    }
    csv << "fig3c_lifetimes," << b << ",t0," << shortest(f.t0) << ",,,," << f.thetas << ",true,\n";
    csv << "fig3c_lifetimes," << b << ",theta_c," << shortest(f.theta_c) << ",95% ["
        << shortest(f.theta_c_lo) << " " << shortest(f.theta_c_hi) << "],,," << f.thetas
        << ",true,\n";
    csv << "fig3c_lifetimes," << b << ",p," << shortest(f.p) << ",95% [" << shortest(f.p_lo) << " "
        << shortest(f.p_hi) << "],,," << f.thetas << ",true,\n";
  }

 private:
  static nlohmann::json fit_json(const FitResult& f, int points);
  static nlohmann::json lifetime_json(const LifetimeLawFit& f);
};

nlohmann::json FitRecord::fit_json(const FitResult& f, int points) {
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

nlohmann::json FitRecord::lifetime_json(const LifetimeLawFit& f) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json("inf"); };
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
    j["theta_c"] = {{"value", f.theta_c}, {"interval_95", {num(f.theta_c_lo), num(f.theta_c_hi)}}};
    j["p"] = {{"value", f.p}, {"interval_95", {num(f.p_lo), num(f.p_hi)}}};
    j["log_likelihood"] = f.log_likelihood;
  }
  return j;
}

std::vector<std::string> branch_names(const std::vector<Cell>& cells) {
  std::vector<std::string> branches;
  for (const Cell& c : cells)
    if (std::find(branches.begin(), branches.end(), c.branch) == branches.end())
      branches.push_back(c.branch);
  return branches;
}

// The points behind Fig. 3: one row per branch and theta.
void write_fig3_csv(const fs::path& path, const std::vector<Cell>& cells) {
  std::ofstream csv(path);
  csv << "branch,theta,runs,sustained,settled,failed,q_tilde_mean,q_tilde_error,settling_runs,"
         "settling_time_mean,settling_time_error,settling_complete\n";
  for (const Cell& c : cells)
    csv << c.branch << ',' << shortest(c.theta) << ',' << c.runs << ',' << c.sustained << ','
        << c.settled << ',' << c.failed << ',' << shortest(c.q_mean) << ',' << shortest(c.q_err)
        << ',' << c.ts_runs << ',' << shortest(c.ts_mean) << ',' << shortest(c.ts_err) << ','
        << (c.ts_complete() ? "true" : "false") << '\n';
}

bool settles_for_good(const std::string& b) {
  return b == "trigger" || b == "down";
}

// Fig. 3a's flux law per branch (with the retired jump estimate beside it), and Fig. 3c's
// settling law where the branch settles for good.
Fits fit_flux_and_settling(const std::vector<Cell>& cells, const std::vector<std::string>& branches,
                           FitRecord& record) {
  Fits fits;
  for (const std::string& b : branches) {
    int points = 0;
    fits.flux[b] = fit_branch_flux(cells, b, &points);
    record.add("fig3a", b, fits.flux[b], points);
    record.json["fig3a"][b]["jump_at_onset"] = jump_json(jump_at_onset(cells, b));
  }
  for (const std::string& b : branches) {
    if (!settles_for_good(b)) continue;
    std::vector<double> x, y, e;
    for (const Cell& c : cells)
      // Only where every run settled: a mean that leaves out the runs still going at the end
      // is biased low, most of all near theta_c where the law diverges.
      if (c.branch == b && c.ts_complete() && c.ts_mean > 0)
        x.push_back(c.theta), y.push_back(c.ts_mean), e.push_back(c.ts_err);
    FitResult f;
    f.names = {"t0", "theta_c", "p"};
    if (x.size() >= 4)
      f = fit_settling(x, y, fit_weights(y, e));
    else
      f.message = "needs 4 or more theta values at which every run settled (has " +
                  std::to_string(x.size()) + ")";
    fits.settling[b] = f;
    record.add("fig3c", b, f, static_cast<int>(x.size()));
  }
  return fits;
}

// The lifetimes of one branch's valid runs, per theta in the order the rows give them.
std::vector<ThetaLifetimes> lifetimes_by_theta(const std::vector<ResultRow>& rows,
                                               const std::string& b) {
  std::vector<ThetaLifetimes> data;
  for (const ResultRow& r : rows) {
    if (r.branch != b || r.status != "ok" || !std::isfinite(r.lifetime)) continue;
    auto it = std::find_if(data.begin(), data.end(),
                           [&](const ThetaLifetimes& d) { return d.theta == r.theta; });
    if (it == data.end()) it = data.insert(data.end(), {r.theta, {}});
    it->lifetimes.push_back({r.lifetime, r.lifetime_censored});
  }
  return data;
}

// Fig. 3c from the lifetimes (every branch that has them): the settling law as the mean
// lifetime, fitted to every run with censoring (app/analysis/lifetime.h).
std::map<std::string, LifetimeLawFit> fit_lifetimes(const std::vector<ResultRow>& rows,
                                                    const std::vector<std::string>& branches,
                                                    FitRecord& record) {
  std::map<std::string, LifetimeLawFit> fits;
  for (const std::string& b : branches) {
    const std::vector<ThetaLifetimes> data = lifetimes_by_theta(rows, b);
    if (data.empty()) continue;
    fits[b] = fit_lifetime_law(data);
    record.add(b, fits[b]);
  }
  return fits;
}

// Thresholds straight from the runs.
void record_thresholds(const std::vector<Cell>& cells, const std::vector<std::string>& branches,
                       nlohmann::json& json) {
  for (const std::string& b : branches) {
    const Thresholds t = thresholds(cells, b);
    json["thresholds"][b] = {
        {"highest_theta_with_a_stopped_run", t.highest_stopped},
        {"lowest_theta_with_a_sustained_run", t.lowest_sustained},
        {"lowest_theta_above_which_every_run_is_sustained", t.lowest_all_sustained},
        {"highest_theta_below_the_lowest_sustained_at_which_every_run_stopped",
         t.highest_all_stopped}};
  }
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
    auto [kept, stopped] = plot::filled_and_open(branch_title(b), st.color, st.marker);
    for (const Cell& c : cells) {
      if (c.branch != b) continue;
      if (std::isfinite(lo) && c.theta < lo) continue;
      if (std::isfinite(hi) && c.theta > hi) continue;
      add_flux_point(c, kept, stopped);
    }
    if (!kept.x.empty()) p.series.push_back(kept);
    if (!stopped.x.empty()) p.series.push_back(stopped);
    const auto f = fits.flux.find(b);
    if (f != fits.flux.end() && f->second.ok) {
      const Eigen::VectorXd& q = f->second.p;
      double tmax = 0;
      for (const Cell& c : cells)
        if (c.branch == b) tmax = std::max(tmax, c.theta);
      p.series.push_back(flux_fit_curve(q, tmax, st.color));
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

// Fig. 3b's theta range: the options' zoom, or the band where some branch keeps going and
// another stops, widened to the next theta of the grid on each side with a margin.
std::pair<double, double> onset_range(const std::vector<Cell>& cells,
                                      const std::vector<std::string>& branches,
                                      const FigureOptions& o) {
  if (std::isfinite(o.zoom_min) && std::isfinite(o.zoom_max)) return {o.zoom_min, o.zoom_max};
  double band_lo = kNaN, band_hi = kNaN;
  for (const std::string& b : branches) {
    const Thresholds t = thresholds(cells, b);
    const double s = t.lowest_sustained, h = t.highest_stopped;
    if (std::isfinite(s)) band_lo = std::isfinite(band_lo) ? std::min(band_lo, s) : s;
    if (std::isfinite(h)) band_hi = std::isfinite(band_hi) ? std::max(band_hi, h) : h;
  }
  if (!std::isfinite(band_lo) && !std::isfinite(band_hi)) return {o.zoom_min, o.zoom_max};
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
  return {std::max(0.0, g0 - m), g1 + m};
}

// Fig. 3c: mean settling times, with the settling law where it was fitted.
Panel settling_panel(const std::vector<Cell>& cells, const std::vector<std::string>& branches,
                     const Fits& fits) {
  Panel p;
  p.title = "Fig. 3c: mean time for the flux to stop";
  p.x.label = "Shields number θ";
  p.y.label = "mean settling time (s)";
  bool censored = false;  // some theta with runs still going at the end
  p.y.min = 0;
  p.legend_right = false;
  for (const std::string& b : branches) {
    if (!settles_for_good(b)) continue;
    const BranchStyle st = style(b);
    auto [s, partial] = plot::filled_and_open(branch_title(b), st.color, st.marker);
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
      Series curve = plot::fit_curve(st.color, 9);
      const double t0 = *std::min_element(s.x.begin(), s.x.end()) * 0.8;
      for (int k = 0; k <= 300; ++k) {
        const double t = t0 + (q(1) - t0) * (1 - std::pow(1 - k / 300.0, 3)) * 0.999;
        curve.x.push_back(t);
        curve.y.push_back(settling_law(t, q(0), q(1), q(2)));
      }
      p.series.push_back(curve);
      const auto& sg = f->second.sigma;
      p.notes.push_back(b + " fit: t0 = " + format_plus_minus(q(0), sg(0)) + " s, θc = " +
                        format_plus_minus(q(1), sg(1)) + ", p = " + format_plus_minus(q(2), sg(2)));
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
  return p;
}

// Fig. 3c from the lifetimes: tau per theta with its 95% interval, and the fitted law.
Panel lifetime_panel(const std::vector<Cell>& cells,
                     const std::map<std::string, LifetimeLawFit>& lifetime_fits) {
  Panel p;
  p.title = "Fig. 3c: lifetime of saltation against the Shields number";
  p.x.label = "Shields number θ";
  p.y.label = "lifetime [s] (exponential, 95% interval)";
  p.y.log = true;
  bool open_any = false;
  for (const auto& [b, f] : lifetime_fits) {
    const BranchStyle st = style(b);
    auto [mid, open] = plot::filled_and_open(branch_title(b), st.color, st.marker);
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
      Series curve = plot::fit_curve(st.color, 9);
      double lo = f.theta_c;
      for (const Cell& c : cells)
        if (c.branch == b) lo = std::min(lo, c.theta);
      for (int i = 0; i <= 300; ++i) {
        const double t = lo + (f.theta_c - lo) * (1 - std::pow(1 - i / 300.0, 3)) * 0.995;
        curve.x.push_back(t);
        curve.y.push_back(f.t0 * std::pow(t / (f.theta_c - t), f.p));
      }
      p.series.push_back(curve);
      auto bound = [](const char* pattern, double v) {
        return std::isfinite(v) ? format(pattern, v) : std::string("open");
      };
      p.notes.push_back(b + ": t0 = " + bound("%.3g", f.t0) + " s, θc = " +
                        bound("%.4g", f.theta_c) + " (95%: " + bound("%.4g", f.theta_c_lo) +
                        " to " + bound("%.4g", f.theta_c_hi) + "), p = " + bound("%.2f", f.p) +
                        " (95%: " + bound("%.2f", f.p_lo) + " to " + bound("%.2f", f.p_hi) + ")");
    } else {
      p.notes.push_back(b + ": no fit (" + f.message + ")");
    }
  }
  p.notes.insert(
      p.notes.begin(),
      "Dashed: lifetime = t0 [θ / (θc − θ)]^p fitted to every run's lifetime with censoring:");
  if (open_any)
    p.notes.push_back(
        "Open markers: no run died within the cap; the lifetime is above the "
        "marker (95%).");
  return p;
}

void save_panel(Panel p, const fs::path& path, const FigureOptions& o, int extra_height = 0) {
  Figure fig;
  fig.panels.push_back(std::move(p));
  fig.panel_height += extra_height;
  save_png(fig, path, o);
}

}  // namespace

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
  const std::vector<std::string> branches = branch_names(cells);

  write_fig3_csv(out / "fig3.csv", cells);
  FitRecord record(out / "fits.csv");
  const Fits fits = fit_flux_and_settling(cells, branches, record);
  const auto lifetime_fits = fit_lifetimes(rows, branches, record);
  record_thresholds(cells, branches, record.json);
  // Figs. 4 and 5 (height profiles of the sustained trigger runs) and the Bagnold focus.
  make_profile_figures(dir, rows, o, out.string(), record.json, record.csv);
  record.json["runs"] = rows.size();
  record.json["uncertainties"] = "1 sigma from the covariance (J^T W J)^-1 scaled by chi2/dof";
  std::ofstream(out / "fits.json") << record.json.dump(2) << '\n';

  save_panel(
      flux_panel(cells, fits, kNaN, kNaN, "Fig. 3a: saturated flux against the Shields number"),
      out / "fig3a.png", o);
  const auto [lo, hi] = onset_range(cells, branches, o);
  save_panel(flux_panel(cells, fits, lo, hi, "Fig. 3b: the onset (metastable band)"),
             out / "fig3b.png", o);
  save_panel(settling_panel(cells, branches, fits), out / "fig3c.png", o);
  if (!lifetime_fits.empty()) {
    Panel p = lifetime_panel(cells, lifetime_fits);
    const int notes = static_cast<int>(p.notes.size());
    save_panel(std::move(p), out / "fig3c_lifetimes.png", o, 25 * notes);
  }
  make_fig2(dir, rows, branches, o, out);
  if (!o.quiet)
    std::fprintf(stderr, "saltation figures: %zu runs -> %s/\n", rows.size(), out.c_str());
  return 0;
}

}  // namespace saltation::sweep
