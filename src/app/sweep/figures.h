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

#include <cstdint>
#include <string>
#include <vector>

#include "app/sweep/cells.h"

namespace saltation::sweep {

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
