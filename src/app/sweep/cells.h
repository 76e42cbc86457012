// The points and fits of Fig. 3, per (branch, theta), from the rows of results.csv. `saltation
// figures` (app/sweep/figures.h) and `saltation compare` (app/sweep/compare.h) read sweeps through
// the same functions, so both commands fit alike.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/analysis/fits.h"
#include "app/analysis/lifetime.h"
#include "app/analysis/onset_estimator.h"
#include "app/sweep/results.h"

namespace saltation::sweep {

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

/// Error bars a fit can weigh by: the points' own, or where one is missing, the median relative
/// error of the others (all equal relative weights when none has one).
std::vector<double> fit_weights(const std::vector<double>& y, const std::vector<double>& err);

}  // namespace saltation::sweep
