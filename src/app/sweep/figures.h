// The paper's figures from the merged results of a sweep (DIR/results.csv), each a PNG and the CSV
// behind it in DIR/figures/:
//   fig2.png   flux series q~(t) of chosen runs (the plan's [[fig2]] entries);
//   fig3a.png  saturated q~ against theta per branch, with the fit q~0 + A (theta - theta_c)
//   theta^(1/2); fig3b.png  the same around the onset (the metastable band); fig3c.png  mean
//   settling time against theta with the fit t0 [theta / (theta_c - theta)]^p; fits.json, fits.csv:
//   every fitted parameter with its uncertainty, and the thresholds read off the runs directly
//   (highest theta that settled, lowest theta that kept going, per branch).
//
// The fits are those of app/analysis/fits.h.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/analysis/fits.h"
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
  double lifetime = kNaN;          // s after t_target until the flux stopped, or observed so far
  bool lifetime_censored = false;  // the run ended first
  double live_q_tilde = kNaN, live_error = kNaN;
  double live_seconds = 0;
  double airborne_mean = kNaN;  // grains above h0 in the live window
  std::string commit,
      build_type;  // of the build that ran it (summary.json; "" before they were kept)
};

/// The header of results.csv.
const std::string& results_header();
void write_results(const std::string& path, const std::vector<ResultRow>& rows);
/// Reads results.csv; throws std::runtime_error naming the file and line.
std::vector<ResultRow> read_results(const std::string& path);

/// Shortest text that reads back as the same double ("nan" for NaN).
std::string format_double(double v);

// ---------------------------------------------------------------------------------------------
// The points and fits of Fig. 3, per (branch, theta); `saltation compare` (app/sweep/compare.h)
// reads several sweeps through the same functions, so both commands fit alike.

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
  std::string message;  // why not, when !ok
  double theta_lo = kNaN, theta_hi = kNaN;
  FitResult lo, hi;  // the fits with theta_c = theta_lo and theta_hi
  int points = 0;
  double sigmas = kNaN;  // q~0 / sigma(q~0) of the fit at theta_lo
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
