// The paper's figures from the merged results of a sweep (DIR/results.csv), each a PNG and the CSV
// behind it in DIR/figures/:
//   fig2.png   flux series q~(t) of chosen runs (the plan's [[fig2]] entries);
//   fig3a.png  saturated q~ against theta per branch, with the fit q~0 + A (theta - theta_c)
//   theta^(1/2); fig3b.png  the same around the onset (the metastable band); fig3c.png  mean
//   settling time against theta with the fit t0 [theta / (theta_c - theta)]^p; fits.json, fits.csv:
//   every fitted parameter with its uncertainty, and the thresholds read off the runs directly
//   (highest theta that settled, lowest theta that kept going, per branch).
//
// The fits are weighted nonlinear least squares (Levenberg-Marquardt, below; header-only so the
// tests can call it). Uncertainties are the square roots of the covariance diagonal,
// (J^T W J)^-1 scaled by chi^2 / dof as scipy's curve_fit does by default: the error bars of
// single runs (block averages) are only relative weights, the scatter about the fit sets the scale.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <nlohmann/json.hpp>
#include <vector>

#include "app/analysis/lifetime.h"
#include "app/analysis/onset_estimator.h"

namespace saltation::sweep {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// Results table.

/// One run of a sweep, as a row of results.csv.
struct ResultRow {
  std::string branch;  // trigger, perturbation, lift, down
  double theta = 0;    // target Shields number
  std::uint64_t seed = 0;
  std::string status;              // ok, or failed (numerical failure; see the run's summary.json)
  bool sustained = false;          // status ok, the flux had not stopped at the end, and it flowed
                                   // (|q~| >= measure.stop_flux) in at least half of the window
  double flowing_fraction = kNaN;  // share of the window's samples with |q~| >= measure.stop_flux
  double q_tilde = 0;              // saturated q~ over the stationary window (as measured)
  double error = 0;                // its block-averaged standard error
  double window_start = 0, window_end = 0;  // s, the stationary window
  bool settled = false;                     // the flux stopped for good
  double settling_time = kNaN;  // s after t_target when the flux stopped (NaN when it did not)
  double t_target = 0;          // s, when the target theta was reached (down: hold + ramp; else 0)
  double q_tilde_at_target = kNaN;  // q~ when the target was reached (down: was it saltating?)
  int airborne_at_target = -1;
  double t_end = 0;  // s, end of the run (earlier than planned when it settled)
  long steps = 0;
  double wall_seconds = 0;
  double particle_steps_per_second = 0;
  int n_grains = 0;  // mobile grains
  double width = 0;  // D_mean
  int perturbations = 0;
  std::string run;  // folder of the run, relative to the results folder
  // Lifetime at the target theta and the flux while alive (app/analysis/lifetime.h), from the run's
  // time series.
  double lifetime = kNaN;  // s after t_target until the flux stopped, or observed so far
  bool lifetime_censored = false;  // the run ended first
  double live_q_tilde = kNaN, live_error = kNaN;
  double live_seconds = 0;
  double airborne_mean = kNaN;  // grains above h0 in the live window
  std::string commit, build_type;  // of the build that ran it (summary.json; "" before they were kept)
};

/// The header of results.csv.
const std::string& results_header();
void write_results(const std::string& path, const std::vector<ResultRow>& rows);
/// Reads results.csv; throws std::runtime_error naming the file and line.
std::vector<ResultRow> read_results(const std::string& path);

/// Shortest text that reads back as the same double ("nan" for NaN).
std::string format_double(double v);

// ---------------------------------------------------------------------------------------------
// Fits.

struct FitResult {
  bool ok = false;
  std::string message;             // what went wrong, when !ok
  std::vector<std::string> names;  // parameter names
  Eigen::VectorXd p;               // best parameters
  Eigen::VectorXd sigma;           // 1-sigma uncertainties (NaN when dof = 0)
  Eigen::MatrixXd cov;             // covariance (scaled by chi^2/dof)
  double chi2 = 0;                 // sum of squared weighted residuals at p
  int dof = 0;                     // points - parameters
  int iterations = 0;
};

/// Model value at x and its gradient with respect to the parameters.
using CurveFn = std::function<double(double x, const Eigen::VectorXd& p, Eigen::VectorXd& grad)>;
/// Parameters the model accepts (a step that leaves them is refused).
using ValidFn = std::function<bool(const Eigen::VectorXd& p)>;

inline double weighted_chi2(const std::vector<double>& x, const std::vector<double>& y,
                            const std::vector<double>& sigma, const Eigen::VectorXd& p,
                            const CurveFn& f) {
  Eigen::VectorXd g(p.size());
  double chi2 = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = (y[i] - f(x[i], p, g)) / sigma[i];
    chi2 += r * r;
  }
  return chi2;
}

/// Weighted least squares by Levenberg-Marquardt (Marquardt's diagonal scaling).
inline FitResult levenberg_marquardt(const std::vector<double>& x, const std::vector<double>& y,
                                     const std::vector<double>& sigma, Eigen::VectorXd p,
                                     const CurveFn& f, const ValidFn& valid = {},
                                     int max_iterations = 1000) {
  FitResult r;
  const int n = static_cast<int>(x.size()), m = static_cast<int>(p.size());
  r.dof = n - m;
  if (n < m) {
    r.message = "needs at least " + std::to_string(m) + " points (has " + std::to_string(n) + ")";
    return r;
  }
  for (double s : sigma)
    if (!(s > 0) || !std::isfinite(s)) {
      r.message = "every point needs an error bar > 0";
      return r;
    }
  auto normal = [&](const Eigen::VectorXd& q, Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr) {
    jtj.setZero(m, m);
    jtr.setZero(m);
    Eigen::VectorXd g(m);
    double chi2 = 0;
    for (int i = 0; i < n; ++i) {
      const double w = 1 / (sigma[i] * sigma[i]);
      const double res = y[i] - f(x[i], q, g);
      jtj.noalias() += w * g * g.transpose();
      jtr.noalias() += w * res * g;
      chi2 += w * res * res;
    }
    return chi2;
  };
  if (valid && !valid(p)) {
    r.message = "the starting point is outside the model's domain";
    return r;
  }
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jtr;
  double chi2 = normal(p, jtj, jtr);
  double lambda = 1e-3;
  int it = 0;
  bool converged = false;
  while (!converged && it < max_iterations) {
    ++it;
    bool improved = false;
    for (int tries = 0; tries < 60 && !improved; ++tries) {
      Eigen::MatrixXd a = jtj;
      for (int k = 0; k < m; ++k) a(k, k) += lambda * std::max(jtj(k, k), 1e-300);
      const Eigen::VectorXd step = a.ldlt().solve(jtr);
      const Eigen::VectorXd q = p + step;
      if (!step.allFinite() || (valid && !valid(q))) {
        lambda *= 10;
        continue;
      }
      const double c = weighted_chi2(x, y, sigma, q, f);
      if (std::isfinite(c) && c <= chi2) {
        const double drop = chi2 - c;
        const bool small_step = (step.array().abs() <= 1e-13 * (p.array().abs() + 1e-300)).all();
        p = q;
        chi2 = normal(p, jtj, jtr);
        lambda = std::max(lambda / 10, 1e-15);
        improved = true;
        if (drop <= 1e-13 * chi2 || small_step) converged = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) converged = true;  // no step lowers chi^2: at the minimum, to rounding
  }
  r.iterations = it;
  if (!converged) {
    r.message = "did not converge in " + std::to_string(max_iterations) + " iterations";
    return r;
  }
  r.p = p;
  r.chi2 = chi2;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
  if (!lu.isInvertible()) {
    r.message = "the parameters are not all determined by the data (singular normal matrix)";
    return r;
  }
  r.cov = lu.inverse();
  if (r.dof > 0) r.cov *= chi2 / r.dof;
  r.sigma.resize(m);
  for (int k = 0; k < m; ++k) r.sigma(k) = r.dof > 0 ? std::sqrt(r.cov(k, k)) : kNaN;
  r.ok = r.p.allFinite();
  if (!r.ok) r.message = "the fit ran off to non-finite parameters";
  return r;
}

/// The paper's saturated flux: q~0 + A (theta - theta_c) theta^(1/2).
inline double flux_law(double theta, double q0, double a, double theta_c) {
  return q0 + a * (theta - theta_c) * std::sqrt(theta);
}

/// Fits q~0, A, theta_c (in that order). The law is linear in (q~0, A, A theta_c): the linear
/// solution starts the nonlinear fit, which then gives the covariance in the paper's parameters.
inline FitResult fit_flux(const std::vector<double>& theta, const std::vector<double>& q,
                          const std::vector<double>& sigma) {
  const int n = static_cast<int>(theta.size());
  Eigen::VectorXd p0(3);
  if (n >= 3) {
    Eigen::MatrixXd a(n, 3);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      const double w = 1 / sigma[i];
      a(i, 0) = w;
      a(i, 1) = w * theta[i] * std::sqrt(theta[i]);
      a(i, 2) = -w * std::sqrt(theta[i]);
      b(i) = w * q[i];
    }
    const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b);
    p0 << c(0), c(1), std::abs(c(1)) > 0 ? c(2) / c(1) : 0.0;
    if (!p0.allFinite()) p0 << 0, 1, 0;
  } else {
    p0 << 0, 1, 0;
  }
  const CurveFn f = [](double t, const Eigen::VectorXd& p, Eigen::VectorXd& g) {
    const double s = std::sqrt(t);
    g(0) = 1;
    g(1) = (t - p(2)) * s;
    g(2) = -p(1) * s;
    return flux_law(t, p(0), p(1), p(2));
  };
  FitResult r = levenberg_marquardt(theta, q, sigma, p0, f);
  r.names = {"q0", "A", "theta_c"};
  return r;
}

/// The flux law with theta_c fixed (at an onset read off the runs): q0 and A (in that order) by
/// weighted linear least squares, with uncertainties from the covariance scaled by chi2/dof as
/// in the free fit. Needs 3 points or more (NaN uncertainties with 2).
inline FitResult fit_flux_at(const std::vector<double>& theta, const std::vector<double>& q,
                             const std::vector<double>& sigma, double theta_c) {
  FitResult r;
  r.names = {"q0", "A"};
  const int n = static_cast<int>(theta.size());
  if (n < 2) {
    r.message = "needs 2 or more points (has " + std::to_string(n) + ")";
    return r;
  }
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    const double w = 1 / sigma[i];
    a(i, 0) = w;
    a(i, 1) = w * (theta[i] - theta_c) * std::sqrt(theta[i]);
    b(i) = w * q[i];
  }
  const Eigen::MatrixXd ata = a.transpose() * a;
  r.p = ata.ldlt().solve(a.transpose() * b);
  r.chi2 = (a * r.p - b).squaredNorm();
  r.dof = n - 2;
  const double scale = r.dof > 0 ? r.chi2 / r.dof : std::numeric_limits<double>::quiet_NaN();
  r.cov = ata.inverse() * scale;
  r.sigma = r.cov.diagonal().cwiseSqrt();
  r.ok = r.p.allFinite();
  if (!r.ok) r.message = "singular: the points do not fix q0 and A";
  return r;
}

/// The paper's settling time: t0 [theta / (theta_c - theta)]^p, for theta < theta_c.
inline double settling_law(double theta, double t0, double theta_c, double p) {
  return t0 * std::pow(theta / (theta_c - theta), p);
}

/// Fits t0, theta_c, p (in that order), with theta_c above every theta of the data. Start: the
/// best of a scan over theta_c of the linear fit of ln t = ln t0 + p ln(theta / (theta_c - theta)).
inline FitResult fit_settling(const std::vector<double>& theta, const std::vector<double>& t,
                              const std::vector<double>& sigma) {
  const int n = static_cast<int>(theta.size());
  FitResult fail;
  fail.names = {"t0", "theta_c", "p"};
  if (n < 3) {
    fail.message = "needs at least 3 points (has " + std::to_string(n) + ")";
    return fail;
  }
  const double top = *std::max_element(theta.begin(), theta.end());
  const CurveFn f = [](double th, const Eigen::VectorXd& p, Eigen::VectorXd& g) {
    const double v = settling_law(th, p(0), p(1), p(2));
    g(0) = std::pow(th / (p(1) - th), p(2));
    g(1) = -p(2) * v / (p(1) - th);
    g(2) = v * std::log(th / (p(1) - th));
    return v;
  };
  const ValidFn valid = [top](const Eigen::VectorXd& p) {
    return p(1) > top * (1 + 1e-12) && p(0) > 0;
  };
  Eigen::VectorXd best(3);
  double best_chi2 = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 400; ++k) {
    const double tc = top * std::pow(10.0, 1e-4 + 1.0 * k / 400);  // top (1 + 2e-4) .. 10 top
    Eigen::MatrixXd a(n, 2);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      const double w = t[i] / sigma[i];  // sigma of ln t is sigma / t
      a(i, 0) = w;
      a(i, 1) = w * std::log(theta[i] / (tc - theta[i]));
      b(i) = w * std::log(t[i]);
    }
    const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b);
    Eigen::VectorXd p(3);
    p << std::exp(c(0)), tc, c(1);
    if (!p.allFinite()) continue;
    const double chi2 = weighted_chi2(theta, t, sigma, p, f);
    if (chi2 < best_chi2) best_chi2 = chi2, best = p;
  }
  if (!std::isfinite(best_chi2)) {
    fail.message = "no starting point";
    return fail;
  }
  FitResult r = levenberg_marquardt(theta, t, sigma, best, f, valid);
  r.names = fail.names;
  return r;
}

// ---------------------------------------------------------------------------------------------
// The points and fits of Fig. 3, per (branch, theta); `saltation compare` (app/sweep/compare.h) reads
// several sweeps through the same functions, so both commands fit alike.

/// The runs of one branch at one theta.
struct Cell {
  std::string branch;
  double theta = 0;
  int runs = 0, sustained = 0, settled = 0, failed = 0;
  double q_mean = kNaN, q_err = kNaN;    // over the sustained runs
  double ts_mean = kNaN, ts_err = kNaN;  // over the runs that settled (after t_target)
  int ts_runs = 0;
  Survival lifetimes;  // of the valid runs with a lifetime
  PooledFlux live;     // the flux while alive, over the valid runs
  /// Every valid run settled, so ts_mean is the mean settling time. Otherwise runs still going
  /// at the end are left out of ts_mean, which is then only a lower bound (censored).
  bool ts_complete() const { return ts_runs > 0 && ts_runs == runs - failed; }
};

/// One cell per (branch, theta): branches in the order trigger, perturbation, lift, down (then
/// any other, by name), theta ascending within a branch.
std::vector<Cell> aggregate(const std::vector<ResultRow>& rows);

/// The flux law fitted to the sustained points of one branch (q0, A, theta_c); not ok, with a
/// message, when fewer than 4 theta values have a sustained run. `points` (if given) gets the
/// number of points.
FitResult fit_branch_flux(const std::vector<Cell>& cells, const std::string& branch,
                          int* points = nullptr);

/// Thresholds read straight off the runs of one branch (NaN when there is none); failed runs do
/// not count.
struct Thresholds {
  double highest_stopped = kNaN;       // highest theta with a run that was not sustained
  double lowest_sustained = kNaN;      // lowest theta with a sustained run
  double lowest_all_sustained = kNaN;  // lowest theta from which up every run is sustained
  double highest_all_stopped = kNaN;   // highest theta below lowest_sustained where none was
};
Thresholds thresholds(const std::vector<Cell>& cells, const std::string& branch);

/// The live flux of one branch per theta, for the jump estimator (app/analysis/onset_estimator.h).
std::vector<LivePoint> live_points(const std::vector<Cell>& cells, const std::string& branch);

/// RETIRED as an estimate of the jump (kept for comparison with earlier reports): it evaluates the
/// law at theta_lo, where there are no data, and calls a continuous onset a jump whenever runs
/// stop above its zero (tests/app/analysis/test_onset_estimator.cpp). Read live_onset instead.
/// The jump at the onset with theta_c taken from the runs instead of fitted (with data above the
/// onset only, the free fit trades q~0 against theta_c): theta_c lies between the highest theta
/// at which every run stopped (theta_lo) and the lowest with a sustained run (theta_hi), and the
/// flux law is fitted to the sustained points up to kOnsetRegion theta_hi with theta_c fixed at
/// each end. q~0 at the lower end is the smaller, the conservative jump.
constexpr double kOnsetRegion = 3;  // the fits read the sustained theta up to 3 theta_hi
struct JumpAtOnset {
  bool ok = false;
  std::string message;              // why not, when !ok
  double theta_lo = kNaN, theta_hi = kNaN;
  FitResult lo, hi;                 // the fits with theta_c = theta_lo and theta_hi
  int points = 0;
  double sigmas = kNaN;             // q~0 / sigma(q~0) of the fit at theta_lo
};
JumpAtOnset jump_at_onset(const std::vector<Cell>& cells, const std::string& branch);
/// As JSON: the bracket, both fits (q0, A with uncertainties) and the verdict.
nlohmann::json jump_json(const JumpAtOnset& j);
/// "a jump: q~0 >= 0.0012 ± 0.0001 (12 σ)", "no jump: q~0 at the onset consistent with 0", ...
std::string jump_at_onset_verdict(const JumpAtOnset& j);
/// The same without the warning that the estimate is retired.
std::string jump_at_onset_reading(const JumpAtOnset& j);

/// "1.52 ± 0.05": the uncertainty to two significant digits, the value to the same place.
std::string format_plus_minus(double v, double e);

// ---------------------------------------------------------------------------------------------
// Figures.

/// A run the plan asks Fig. 2 to show.
struct Fig2Pick {
  std::string branch;
  double theta = 0;
  std::uint64_t seed = 0;
};

struct FigureOptions {
  bool png = true;             // false: CSVs and fits only
  std::vector<Fig2Pick> fig2;  // empty: a run that settled and one that kept going, near onset
  double zoom_min = kNaN, zoom_max = kNaN;  // theta range of Fig. 3b (NaN: around the onset)
  bool quiet = false;
  std::string out;  // folder of the figures; "" = DIR/figures
};

/// True when `dir` holds files that git tracks (committed figures a redraw would overwrite);
/// false outside a git checkout or without git.
bool holds_committed_files(const std::string& dir);

/// Reads DIR/sweep.json (written by the sweep) for the plan's figure choices, if it is there.
FigureOptions figure_options(const std::string& dir);

/// Makes every figure of DIR (from DIR/results.csv) into DIR/figures/. Returns 0, or 1 after a
/// message on stderr when the results cannot be read.
int make_figures(const std::string& dir, const FigureOptions& options);

}  // namespace saltation::sweep
