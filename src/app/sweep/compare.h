// `saltation compare DIR... [--out OUT] [--label TEXT]... [--branch B]`: merged sweeps side by
// side, for the questions one sweep cannot answer (does the jump q~0 survive in a wider box? how do
// theta_c and q~0 move with the restitution, the stiffness, the damping law?). Each DIR/results.csv
// is read and fitted exactly as `saltation figures` does (app/sweep/figures.h); OUT (default
// out/compare/) gets:
//   compare.png       q~ against theta of one branch, a series per folder (seed means with error
//                     bars, open markers at q~ = 0 for stopped runs, the folder's fit as a line);
//   compare.csv       per folder and theta: runs, sustained runs, mean q~ and its error;
//   compare_fits.csv  per folder: theta_c, q~0, A with 1-sigma uncertainties, chi^2/dof, the
//   compare.json      thresholds read off the runs, and the verdict on the jump (below).
// Verdict: n = q~0 / sigma(q~0); n >= 2 reads "q~0 > 0 at n σ" (a jump by this fit), |n| < 2
// "q~0 consistent with 0 (no jump resolved by this fit)", n <= -2 "q~0 < 0 at |n| σ" (the law
// misfits). The free fit is degenerate near the onset (q~0 and theta_c trade off): the onset
// estimators of app/analysis/onset_estimator.h are the ones to read.
//
// Labels: --label in the order of the folders; else the parameters (summary.json "parameters" of
// each folder's first run) whose values differ between the folders ("width 500 D",
// "restitution 0.5"; a folder that shares a value with most others is not named by it); else the
// folder's name.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace saltation::sweep {

struct CompareOptions {
  std::vector<std::string> dirs;    // merged sweep folders (each with results.csv)
  std::vector<std::string> labels;  // legend entries, in the order of dirs (the rest: default)
  std::string out = "out/compare";
  std::string branch = "trigger";
  bool png = true;  // false: the CSVs and the JSON only
  bool quiet = false;
};

/// The significance q~0 / sigma(q~0) from which a jump counts as found.
constexpr double kJumpSigmas = 2.0;

/// The verdict on the jump from q~0 and its 1-sigma uncertainty (see the top of this file).
std::string jump_verdict(double q0, double sigma);

/// Default labels: `parameters[i]` is the "parameters" object of folder i's first run (null when
/// there is none), `names[i]` the folder's name. The keys whose values differ between the folders
/// that have parameters, formatted as "width 500 D"; of those, a folder is named only by the
/// values it does not share with most folders (by all when it shares every one: the baseline of
/// one-at-a-time sweeps). The folder's name when no key differs (or for a folder without
/// parameters); a label two folders share gets its folder's name added.
std::vector<std::string> default_labels(const std::vector<nlohmann::json>& parameters,
                                        const std::vector<std::string>& names);

/// Runs the comparison; returns 0, or 2 after a message on stderr for bad input (no OUT is made).
int compare_sweeps(const CompareOptions& options);

/// The `compare` subcommand.
class CompareCommand {
 public:
  explicit CompareCommand(CLI::App& app);
  CompareCommand(const CompareCommand&) = delete;
  CompareCommand& operator=(const CompareCommand&) = delete;
  /// Runs the comparison when the command line named it and returns its exit status; else -1.
  int execute() const;

 private:
  CLI::App* command_ = nullptr;
  CompareOptions options_;
  bool no_png_ = false;
};

}  // namespace saltation::sweep
