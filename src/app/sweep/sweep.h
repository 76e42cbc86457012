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
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/sweep/figures.h"
#include "core/scene.h"

namespace saltation::sweep {

/// A bad plan file: names the file, line and key (exit status 2).
struct PlanError : InputError {
  using InputError::InputError;
};

struct Plan {
  std::string path;             // the plan file
  std::string name;             // [plan] name (default: the file's stem)
  std::string scene;            // base scene, resolved against the plan's folder
  std::string scene_text;       // that file as read with the plan: every run parses this, so an
                                // edit of the file while the sweep runs changes none of its runs
  std::vector<double> shields;  // target Shields numbers
  std::vector<std::uint64_t>
      seeds;                  // run.seed of each run (also the bed's, unless the scene fixes it)
  double duration = 0;        // s simulated at the target theta
  double measure_start = -1;  // s after reaching the target; < 0: the scene's, else 0.4 duration
  std::vector<std::string> branches = {"trigger", "perturbation", "lift", "down"};  // or restart
  bool stop_when_settled = true;
  std::vector<std::string> sets;  // --set overrides for every run
  double perturbation_probability = 0.2;
  double perturbation_interval = -1;  // s; < 0: the scene's
  double lift = 0.425;
  double down_from = 0.1, down_hold = 2.0, down_ramp = 1.0;
  double restart_at = 0.2, restart_probability = 0.2;
  std::vector<Fig2Pick> fig2;
  double zoom_min = kNaN, zoom_max = kNaN;
};

/// Reads and checks a plan; throws PlanError.
Plan load_plan(const std::string& path);

/// One run of a sweep.
struct RunSpec {
  int index = 0;  // position in the plan's order
  std::string branch;
  double theta = 0;
  std::uint64_t seed = 0;
  std::string rel;                // runs/<branch>/theta_<x>/seed_<n>
  std::vector<std::string> sets;  // overrides on the base scene, in order
  double t_target = 0;            // s, when the target theta is reached
  double duration = 0;            // s, the whole run
  bool ramp = false;              // down: a shields event from down_from to theta
  double ramp_t0 = 0, ramp_t1 = -1;
  double perturb_at = -1;  // restart: the one perturbation (s; < 0: none)
  double perturb_probability = 0;
  /// What identifies the run (kept in its run.json; a finished run is reused only if it matches).
  nlohmann::json identity() const;
};

/// Folder name of a Shields number: theta_0.05 (shortest text that reads back the same).
std::string theta_folder(double theta);

/// Every run of the plan, in its fixed order. `extra_sets` (from the command line) follow the
/// plan's own. Throws SceneError when the base scene or an override is bad.
std::vector<RunSpec> expand(const Plan& plan, const std::vector<std::string>& extra_sets);

/// The scene of one run: the base scene with the run's overrides and (down) its shields ramp.
Scene scene_for(const Plan& plan, const RunSpec& run);

/// Gathers the finished runs of the sweep folders into out/results.csv; returns the rows.
std::vector<ResultRow> merge_runs(const std::vector<std::string>& dirs, const std::string& out,
                                  bool quiet);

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
  double speed_ = 8.0;
  // merge / figures
  std::vector<std::string> dirs_;
  std::string merge_out_, figures_dir_, figures_out_;
  bool no_figures_ = false, no_png_ = false, force_ = false;
};

}  // namespace saltation::sweep
