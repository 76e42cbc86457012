// The runs of a plan: each (branch, theta, seed) with the overrides that make its scene, in the
// plan's fixed order (branches, then theta, then seeds, as listed), and a shard's share of them.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/sweep/plan.h"
#include "core/scene.h"

namespace saltation::sweep {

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
  /// The down runs of a seed share their hold, the time before the ramp: the target enters only
  /// through the ramp. Runs with the same key have the same hold ("" : a run that shares none).
  std::string hold_key() const;
  /// s, where a shared hold's state is kept: a hundredth of a second before the ramp, far more
  /// than a step (the ramp acts at the first step at or past its start).
  double hold_end() const { return ramp_t0 - 0.01; }
};

/// Whether the run shares its hold with its seed's other down runs: it has a hold key and its
/// scene (scene_for) writes no grains.csv, which wants every sample from t = 0.
bool shares_hold(const RunSpec& run, const Scene& scene);

/// Folder name of a Shields number: theta_0.05 (shortest text that reads back the same).
std::string theta_folder(double theta);

/// Every run of the plan, in its fixed order. `extra_sets` (from the command line) follow the
/// plan's own. Throws SceneError when the base scene or an override is bad.
std::vector<RunSpec> expand(const Plan& plan, const std::vector<std::string>& extra_sets);

/// The scene of one run: the base scene with the run's overrides and (down) its shields ramp.
Scene scene_for(const Plan& plan, const RunSpec& run);

/// `--shard i/N`: runs i, i+N, i+2N, ... of the plan's order (for job arrays).
struct Shard {
  int index = 0, count = 1;
};

/// Reads "i/N" into `s` (an empty text is the whole plan); false when it is not 0 <= i < N.
bool parse_shard(const std::string& text, Shard& s);

}  // namespace saltation::sweep
