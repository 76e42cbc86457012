// The folders of `saltation compare` (app/sweep/compare.h) as read and fitted, and the panels
// drawn from them: the flux per folder (a), its onset region (b), the live flux against theta
// and the lifetimes against the box width.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "app/plot/plot.h"
#include "app/sweep/cells.h"

namespace saltation::sweep {

/// One compared sweep folder: its cells of the compared branch, its fits and verdicts.
struct Folder {
  std::string dir, name, label, label_source;
  std::vector<Cell> cells;  // of the compared branch
  int runs = 0;
  std::string first_run;      // relative to dir
  nlohmann::json parameters;  // of the first run; null when it has no summary.json
  FitResult fit;
  int points = 0;
  Thresholds thr;
  // The flux where the runs start to keep going: the mean q~ of the sustained seeds at the
  // lowest theta with a sustained run, the size of a jump as the runs show it (no fit).
  double onset_q = kNaN, onset_q_err = kNaN;
  double sigmas = kNaN;  // q~0 / sigma(q~0)
  std::string verdict;
  JumpAtOnset jump;              // with theta_c from the runs (retired)
  LiveOnset live;                // the onset from the live flux (app/analysis/onset_estimator.h)
  double width = kNaN;           // D_mean, of the compared branch's runs
  std::set<std::string> builds;  // "commit build_type" of its runs
};

/// (a): q~ against theta, a series per folder, with its fit.
plot::Panel compare_panel(const std::vector<Folder>& folders, const std::string& branch);
/// (b): the onset region of (a), up to twice the highest theta from which a folder's runs all kept
/// going; nullopt when no folder has a sustained run.
std::optional<plot::Panel> onset_panel(const std::vector<Folder>& folders,
                                       const std::string& branch);
/// The live flux against theta per folder; nullopt when no folder has one.
std::optional<plot::Panel> live_panel(const std::vector<Folder>& folders);
/// The exponential lifetime against the box width, a series per theta with its 95% interval;
/// nullopt when no folder has lifetimes.
std::optional<plot::Panel> lifetime_panel(const std::vector<Folder>& folders);

}  // namespace saltation::sweep
