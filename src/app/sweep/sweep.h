// Parameter sweeps for the paper's Fig. 2-3: `saltation sweep PLAN.toml` runs every
// (branch, theta, seed) of a plan, one run per thread, each into its own folder
// DIR/runs/<branch>/theta_<x>/seed_<n>/ (summary.json, timeseries.csv, profiles.csv, run.json);
// `saltation merge DIR...` gathers the finished runs of one or more sweep folders into
// results.csv (and draws the figures); `saltation figures DIR` redraws them.
//
// A run is written into a temporary folder (seed_<n>.tmp-<pid>@<host>) and renamed when it is
// complete, so a folder seed_<n> always holds a finished run: a restarted sweep skips those and
// repeats none, and leftovers of a killed sweep are removed. `--shard i/N` takes runs i, i+N, i+2N,
// ... of the plan's fixed order (branches, then theta, then seeds, as listed), for job arrays.
//
// The branches (each may be left out of a plan):
//   trigger       the scene's trigger grains only: no perturbation, no lift;
//   perturbation  perturbation.probability = [perturbation] probability (0.2), no lift;
//   lift          wind.lift = [lift] coefficient (0.425), no perturbation;
//   down          hysteresis: [down] hold seconds at theta = [down] from (saltation started by the
//                 trigger grains), then a linear ramp of [down] ramp seconds (an [[event]] shields
//                 ramp; 0 = a step) down to the target theta, then the plan's duration there. No
//                 perturbation, no lift. Its stationary window and settling time count from the
//                 end of the ramp (t_target).
//   restart       the metastable band: a bed at rest at the target theta (no trigger grains) gets
//                 one perturbation (probability [restart] probability, 0.2) at t = [restart] at
//                 (0.2 s, before the run could count as settled); does saltation start and live?
//                 No lift, no periodic perturbation; t_target is the perturbation.
// Runs of trigger and down stop once their flux has stopped for run.settle_window (it cannot
// restart), unless the plan says stop_when_settled = false.
//
// The steps live in files of their own: the plan (plan.*) and its runs (run_list.*); where a
// resumed sweep stands (resume.*); one run made into its folder (make_run.*, run_folder.*,
// locks.*); the progress line (progress.*); and merge (merge.*).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "app/sweep/figures.h"
#include "app/sweep/merge.h"
#include "app/sweep/plan.h"
#include "app/sweep/run_list.h"

namespace saltation::sweep {

/// The `sweep`, `merge` and `figures` subcommands.
class SweepCommands {
 public:
  explicit SweepCommands(CLI::App& app);
  SweepCommands(const SweepCommands&) = delete;
  SweepCommands& operator=(const SweepCommands&) = delete;
  /// Runs the subcommand the command line named and returns its exit status; -1 when none of
  /// these was named.
  int execute() const;

 private:
  int sweep() const;
  int merge() const;
  int figures() const;

  CLI::App* sweep_ = nullptr;
  CLI::App* merge_ = nullptr;
  CLI::App* figures_ = nullptr;
  // sweep
  std::string plan_, out_, shard_, bed_cache_;
  std::vector<std::string> sets_;
  int jobs_ = 0;
  bool no_bed_cache_ = false, list_ = false, no_merge_ = false, quiet_ = false;
  double checkpoint_every_ = 600;  // s of wall time
  double rate_ = 3e7;              // --list: particle-steps per second of one job
  // merge / figures
  std::vector<std::string> dirs_;
  std::string merge_out_, figures_dir_, figures_out_;
  bool no_figures_ = false, no_png_ = false, force_ = false;
};

}  // namespace saltation::sweep
