// A sweep's plan file (PLAN.toml): what it asks for, read and checked before anything runs. The
// branches and the keys of each are described in sweep.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "app/sweep/figures.h"
#include "core/errors.h"

namespace saltation::sweep {

/// Every branch a plan may name, in the order a sweep runs them and results.csv lists them.
inline const std::vector<std::string> kBranches = {"trigger", "perturbation", "lift", "down",
                                                   "restart"};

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

}  // namespace saltation::sweep
