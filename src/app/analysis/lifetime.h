// How long saltation lives once established, and what it carries while it lives: per run, the
// lifetime at the target Shields number (censored when the run ended first), the live flux and
// the grains airborne; per (branch, theta), the survival statistics of those lifetimes and the
// live flux pooled over the runs.
//
// Near the onset a saltating population of a few grains dies out by chance after seconds, so
// "still going when a 10 s run ends" moves with the run length and the mean over the survivors
// says little. The lifetime distribution and the flux while alive do not depend on the cap.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "core/measure.h"

namespace saltation::sweep {

/// The part of a run after the target theta is reached that counts as "alive" saltation: the
/// first `skip` s (the flux relaxing to the new wind) and the last `tail` s before the flux
/// stopped (its decay) are left out; a window shorter than `min_length` gives no live flux.
/// Block averages of the live flux use blocks of at least `block` s (at most 10 blocks).
struct LiveWindow {
  double skip = 0.5;        // s
  double tail = 0.5;        // s
  double min_length = 0.5;  // s
  double block = 0.5;       // s
};

/// One run.
struct RunLifetime {
  // s after t_target until the flux stopped (0 when it stopped before); censored: t_end - t_target
  double lifetime = std::numeric_limits<double>::quiet_NaN();
  bool censored = false;  // the run ended before its flux stopped
  double live_q = std::numeric_limits<double>::quiet_NaN();      // mean q~ in the live window
  double live_error = std::numeric_limits<double>::quiet_NaN();  // its block-averaged error
  double live_seconds = 0;                                       // length of the live window
  double airborne = std::numeric_limits<double>::quiet_NaN();    // mean grains above h0 there
};

/// The lifetime and live flux of a run from its time series; the flux has stopped as
/// flux_stopped(sample, stop_flux) says (the rule of the run itself).
RunLifetime run_lifetime(const std::vector<Sample>& samples, double t_target, double stop_flux,
                         const LiveWindow& window = {});

/// One lifetime: observed `time`, and whether the run ended before the flux stopped.
struct Observation {
  double time = 0;
  bool censored = false;
};

/// Survival statistics of the lifetimes at one (branch, theta).
///  - Exponential lifetime (constant hazard), maximum likelihood with censoring: tau = exposure /
///    deaths, exposure = the sum of all observed times. The 95% interval is the profile
///    likelihood's, {tau : 2 [l(tau_hat) - l(tau)] <= 3.84} with l = -d ln tau - T / tau; with no
///    death tau is unbounded above and the interval's lower end is T / 1.92. Each time is floored
///    at `resolution` (the output interval: a flux that stopped before the target was observed to
///    stop within the first sample).
///  - Kaplan-Meier: the median lifetime, the first time the survival estimate reaches 1/2 (NaN
///    when it stays above: the median is beyond the longest time observed, `longest`).
struct Survival {
  int runs = 0, deaths = 0;
  double exposure = 0;                                    // s
  double tau = std::numeric_limits<double>::quiet_NaN();  // inf when no run died
  double tau_lo = std::numeric_limits<double>::quiet_NaN();
  double tau_hi = std::numeric_limits<double>::quiet_NaN();  // inf when not bounded
  double km_median = std::numeric_limits<double>::quiet_NaN();
  double longest = 0;  // s
};
Survival survival(const std::vector<Observation>& lifetimes, double resolution = 0.01);

/// The paper's settling law read as the mean lifetime of saltation below the onset,
/// tau(theta) = t0 [theta / (theta_c - theta)]^p for theta < theta_c (and no death at or above
/// theta_c), fitted to the lifetimes of every run by maximum likelihood with censoring (each run
/// an exponential lifetime of mean tau(theta)). theta_c is only bounded below by the highest
/// theta at which a run died: runs alive at the cap above it are consistent with any theta_c
/// under them. For given theta_c and p the best t0 is closed-form; theta_c and p are found on a
/// grid refined around the best point, and the 95% intervals of p and theta_c are those of the
/// profile likelihood (2 [l_max - l] <= 3.84, the other parameters at their best), read off the
/// grid; an interval that reaches the grid's end is open there (p_hi = inf, theta_c_hi = inf).
struct LifetimeLawFit {
  bool ok = false;
  std::string message;
  double t0 = std::numeric_limits<double>::quiet_NaN();
  double theta_c = t0, theta_c_lo = t0, theta_c_hi = t0;
  double p = t0, p_lo = t0, p_hi = t0;
  double log_likelihood = t0;
  int runs = 0, deaths = 0, thetas = 0;
};
struct ThetaLifetimes {
  double theta = 0;
  std::vector<Observation> lifetimes;
};
LifetimeLawFit fit_lifetime_law(const std::vector<ThetaLifetimes>& data, double resolution = 0.01);

/// The live flux of several runs pooled: the mean weighted by each run's live seconds; its error
/// is the larger of the propagated block errors and the weighted scatter between the runs (two
/// or more runs). Runs without a live window are left out; NaN when none has one.
struct PooledFlux {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();
  int runs = 0;                                                // runs with a live window
  double seconds = 0;                                          // their live seconds
  double airborne = std::numeric_limits<double>::quiet_NaN();  // weighted mean airborne
};
PooledFlux pool_live(const std::vector<RunLifetime>& runs);

}  // namespace saltation::sweep
