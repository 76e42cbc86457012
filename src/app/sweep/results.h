// results.csv: one row per run of a sweep, the table `saltation merge` writes and the figures,
// `saltation compare` and the analyses read.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace saltation::sweep {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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

/// The cells of one CSV line (a trailing comma ends with an empty cell).
std::vector<std::string> split_csv_line(const std::string& line);

}  // namespace saltation::sweep
