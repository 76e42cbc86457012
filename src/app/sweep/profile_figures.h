// The paper's height profiles from a sweep folder, each a PNG and the CSV behind it in
// DIR/figures/:
//   fig4.png  momentum transfer to the grains (a) and grain concentration (b) against the height
//             above the bed, for up to six theta spread over the sustained ones;
//   fig5.png  the modified wind profile u against the height above the bed (log axis), every
//             theta shown in Fig. 4, with the unmodified log profile of the highest theta dashed;
// and into fits.json / fits.csv the Bagnold focus (the height where the modified profiles of
// different theta cross) and the height of the momentum-transfer maximum per theta.
//
// The profiles are those of the sustained runs of one branch (profiles.csv of each run: averages
// over its stationary window on bins of absolute height). Each run's bed height h0 differs, so
// every run is resampled onto one grid of heights above the bed (bin centres (k + 1/2) w, w the
// profile bin) by linear interpolation between its own bins, then averaged over the seeds of a
// theta (mean and standard error per bin).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "app/sweep/figures.h"

namespace saltation::sweep {

/// The seed-averaged profiles of one theta on the common grid of heights above the bed.
struct ThetaProfile {
  double theta = 0;
  int runs = 0;  // runs whose profiles.csv could be read
  std::vector<double> mean_u, err_u, mean_u_log, err_u_log;  // m/s
  std::vector<double> mean_conc, err_conc;                   // solid volume fraction
  std::vector<double> mean_mom, err_mom;                     // N/m^3
  std::vector<int> n;                                        // runs defined at each height
};

/// Every sustained theta of a branch, on one grid.
struct ProfileSet {
  std::string branch;
  double bin = 0;                     // m, grid spacing w
  double d_mean = kNaN;               // m, from the runs' summary.json (NaN when none says)
  std::vector<double> height;         // m above the bed, bin centres
  std::vector<ThetaProfile> thetas;   // increasing theta
  std::vector<std::string> problems;  // runs left out and why
};

/// Reads and averages the profiles of the sustained, ok runs of `branch` listed in rows (their
/// folders relative to dir).
ProfileSet read_profile_set(const std::string& dir, const std::vector<ResultRow>& rows,
                            const std::string& branch);

/// One pair of adjacent theta and the height where their modified wind profiles cross.
struct FocusPair {
  double theta_a = 0, theta_b = 0;
  double height = kNaN;  // m above the bed; NaN when they do not cross above min_height
};

struct Focus {
  bool ok = false;
  std::string message;                 // why not, when !ok
  double height = kNaN, error = kNaN;  // m: mean over the pairs that cross, std / sqrt(n)
  double median = kNaN;                // m: their median (less moved by a pair crossing in noise)
  std::vector<FocusPair> pairs;        // every adjacent pair, crossing or not
};

/// The Bagnold focus: for each pair of adjacent theta, the lowest height above min_height (m)
/// where u_a - u_b changes sign, by linear interpolation between bins. The first bin (at the bed)
/// and bins where either profile is undefined are left out.
Focus bagnold_focus(const ProfileSet& set, double min_height);

/// Height (m above the bed) of the maximum of a profile on the grid, refined by the vertex of the
/// parabola through it and its neighbours (NaN when no bin is defined).
double peak_height(const std::vector<double>& height, const std::vector<double>& values,
                   double* peak_value = nullptr);

/// A local maximum of a profile away from the bed (the paper's Fig. 4 at high theta: the
/// momentum transfer falls from the bed, then rises to a second maximum).
struct RaisedPeak {
  double height = kNaN;      // m above the bed (refined as in peak_height); NaN: none
  double value = kNaN;       // the profile there
  double prominence = kNaN;  // above the lowest bin between min_height and the peak
};

/// The most prominent local maximum above min_height (m) that rises above the lowest bin between
/// min_height and itself by more than twice their combined standard errors (errors NaN, as for a
/// single seed: by more than zero).
RaisedPeak raised_peak(const std::vector<double>& height, const std::vector<double>& values,
                       const std::vector<double>& errors, double min_height);

/// Makes fig4/fig5 (PNG and CSV) into out_dir and adds "focus" and "momentum_peak" to fits_json
/// and their rows to fits_csv (columns figure,branch,parameter,value,uncertainty,chi2,dof,points,
/// ok,message). Never throws for want of data: what is missing goes into the JSON and a note.
void make_profile_figures(const std::string& dir, const std::vector<ResultRow>& rows,
                          const FigureOptions& options, const std::string& out_dir,
                          nlohmann::json& fits_json, std::ostream& fits_csv,
                          const std::string& branch = "trigger");

}  // namespace saltation::sweep
