// `saltation study accuracy`: what the numerical approximations cost and what they buy. A grid
// over the knobs (dt/t_c, stiffness, wind-update interval, feedback relaxation, neighbour skin,
// profile grid), one knob at a time around the default, plus a reference point and the presets.
// Each point: restitution errors of a two-grain and a wall collision (phase-averaged) with the
// scene's grains and contact law, energy drift of an undamped gas, the saturated flux and the
// wind profile of runs of the scene (--scene, onset.toml by default) against the reference, and
// the cost (CPU and wall seconds per simulated second, particle-steps per second). Writes
// accuracy.csv, accuracy.md and accuracy.png.
#pragma once

#include <string>

namespace saltation {

struct StudyOptions {
  bool reduced = false;  // CI-sized grid and runs
  std::string out_dir =
      "out/study";  // where accuracy.{csv,md,png} go (docs/ holds the committed ones)
  int jobs = 0;     // points run in parallel (0: the number of cores)
  std::string scene = "assets/scenes/onset.toml";  // the flux runs' scene
  std::string bed_cache;  // folder of settled beds ("" = settle every time)
  std::string command;    // the command as typed, for the report's header
  bool quiet = false;
};

/// Runs the accuracy study; returns the process exit status (0, or 2 for bad input).
int run_accuracy_study(const StudyOptions& options);

}  // namespace saltation
