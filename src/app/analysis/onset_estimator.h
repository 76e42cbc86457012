// Is there a jump at the onset? An estimator that reads only where there are data.
//
// Input: per theta of one branch (runs started from established saltation), the live flux (q~
// while saltation lived, app/analysis/lifetime.h) and how many runs lived long enough to give one.
// The onset lies between theta_dead, the highest theta below the living ones at which no run lived,
// and theta_alive, the lowest theta of the block at the top of the grid where every theta had a
// living run (one lucky run below a theta where all died does not move it); "lived" means a live
// flux with an error bar (two blocks of 0.5 s: 2 s after the target, with the skip and the tail),
// "no run lived" that the lifetimes are surely short: the upper end of the 95% interval of the
// exponential lifetime is below those 2 s. A theta that is neither (a few runs, each dying after
// 1-3 s) widens the bracket instead of deciding it by the chance of 4 seeds. A straight line q~ = a
// (theta - theta_0) is fitted to the live flux of the lowest living theta (up to 2 theta_alive, at
// least 3 of them); theta_0 is where the flux of the living state extrapolates to zero. In a box
// wide enough that chance plays no part:
//  - Continuous onset: the flux falls to 0 where saltation stops, so theta_0 lies in the bracket
//    [theta_dead, theta_alive] (within its error).
//  - Jump: saltation stops while its flux is still finite, so theta_0 lies below theta_dead. The
//    line is then positive at theta_dead, where there are no living states.
// q~_dead = a (theta_dead - theta_0), the line one grid step below the lowest living theta, is
// the flux saltation still carries where it can no longer live, read next to the data, never an
// extrapolation of a law to where it was not measured; a lower bound on a jump only when the
// jump's flux is many grains (a small population dies by chance above theta_c). In grains:
// n_dead = q~_dead / q~_1, with q~_1 = q~ / airborne at theta_alive, the flux of one grain.
// The live flux at theta_alive (+ 2 sigma) bounds any jump from above. Where in the bracket
// saltation stops the grid does not say: q~_stop, the line at the bracket's middle with the
// bracket's spread (a uniform stop point: a (theta_alive - theta_dead) / sqrt(12)) added to its
// error, is the flux at the stop for the finite-size test.
//
// One box cannot tell a jump from a continuous onset: grains are discrete, so a finite
// population always stops at a finite flux (a few grains' worth), and it dies out by chance above
// theta_0. The box widths tell (finite_size_onset below): a continuous onset stops at a fixed
// small number of grains, so q~_stop falls as 1 / width; a jump stops at a fixed flux per width,
// so q~_stop stays. Both are tested on synthetic sweeps with the real data's grid, seed count,
// cap and noise (tests/app/analysis/test_onset_estimator.cpp).
#pragma once

#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace saltation::sweep {

/// The live flux at one theta.
struct LivePoint {
  double theta = 0;
  double q = std::numeric_limits<double>::quiet_NaN();         // pooled live flux
  double error = std::numeric_limits<double>::quiet_NaN();     // its 1-sigma error
  double airborne = std::numeric_limits<double>::quiet_NaN();  // mean grains above h0 then
  double tau_hi = std::numeric_limits<double>::quiet_NaN();    // upper end of the 95% lifetime
                                                               // interval (inf: not bounded)
  int live_runs = 0;                                           // runs that gave a live flux
  int runs = 0;                                                // valid runs
};

enum class OnsetVerdict { kCannotTell, kMeasured, kMisfit };

struct LiveOnset {
  OnsetVerdict verdict = OnsetVerdict::kCannotTell;
  std::string message;  // why it cannot tell
  double theta_dead = std::numeric_limits<double>::quiet_NaN();
  double theta_alive = std::numeric_limits<double>::quiet_NaN();
  int points = 0;  // living theta in the fit
  double slope = std::numeric_limits<double>::quiet_NaN(), slope_error = slope;
  double theta_zero = slope, theta_zero_error = slope;
  double chi2 = slope;
  int dof = 0;
  double one_grain = slope;  // q~_1: the flux of one airborne grain at theta_alive (0 if unknown)
  double q_alive = slope, q_alive_error = slope;  // live flux at theta_alive, as measured
  double q_dead = slope, q_dead_error = slope;    // the line at theta_dead: jump >= this
  double n_dead = slope;                          // q_dead / one_grain
  double q_stop = slope, q_stop_error = slope;    // the line mid-bracket, with the grid's spread
  double grid_spread = slope;                     // that spread alone
  double jump_upper = slope;                      // q_alive + 2 error: jump <= this
};

/// The estimator above; `points` in any order (theta values distinct).
LiveOnset live_onset(std::vector<LivePoint> points);

/// "saltation stops between theta 0.0055 and 0.006 carrying q~ 0.0010 ± 0.0001 (5 grains) ...",
/// or why it cannot tell.
std::string live_onset_verdict(const LiveOnset& o);
nlohmann::json live_onset_json(const LiveOnset& o);

/// One box's q~_stop.
struct BoxOnset {
  double width = 0;  // D_mean
  double q_stop = 0, error = 0;
  double grid_spread = 0;  // the part of the error from where in the bracket it stopped
};

enum class FiniteSizeVerdict { kCannotTell, kContinuous, kJump };

/// The two laws fitted to q~_stop against the width (weighted least squares, one parameter each):
/// a jump, q~_stop = c (the same flux per width in every box), and a continuous onset,
/// q~_stop = c w_0 / w (the same number of grains, w_0 the narrowest box). The verdict names the
/// law whose chi^2 is lower by 4 or more (a likelihood ratio of e^2, about 2 sigma) when that law
/// itself fits (chi^2 probability above 1%), and for a jump when c is 3 sigma above 0 with the
/// grid's spread counted once, not averaged over the boxes (they share the grid: a stop flux
/// below the grid's resolution is no jump; at 2 sigma, synthetic continuous onsets whose boxes
/// all stopped in the same bracket by chance were called a jump in 6-7% of the sweeps).
/// Otherwise it cannot tell yet. Either way any jump is
/// below jump_bound = c + 2 sigma (that sigma). "Continuous" says what these boxes show: a jump
/// below the bound whose flux is a few grains in them dies by chance as a continuous onset does,
/// and is called continuous as often as not. Needs 2 or more boxes.
struct FiniteSizeOnset {
  FiniteSizeVerdict verdict = FiniteSizeVerdict::kCannotTell;
  std::string message;
  int boxes = 0;
  double jump_c = std::numeric_limits<double>::quiet_NaN(), jump_c_error = jump_c,
         jump_chi2 = jump_c;
  double continuous_c = jump_c, continuous_c_error = jump_c, continuous_chi2 = jump_c;
  double jump_bound = jump_c;
  double jump_sigma = jump_c;  // sigma of c with the grid's spread
};
FiniteSizeOnset finite_size_onset(const std::vector<BoxOnset>& boxes);
std::string finite_size_verdict(const FiniteSizeOnset& f);
nlohmann::json finite_size_json(const FiniteSizeOnset& f);

}  // namespace saltation::sweep
