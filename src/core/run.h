// A whole run of a scene: build the bed and the world (no files yet), then step to the end while
// recording the time series, the profiles and the snapshots the sinks ask for, and write outputs.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/bed.h"
#include "core/measure.h"
#include "core/scene.h"
#include "core/sink.h"
#include "core/world.h"

namespace saltation {

/// Where a long run stands, for a progress line.
struct Progress {
  double t = 0, duration = 0;  // s simulated
  long steps = 0;
  double wall = 0;             // s since the run started
  double q_tilde = 0;
  int airborne = 0;
};

struct RunOptions {
  std::string bed_cache;  // folder of settled beds ("" = settle every time)
};

/// Takes a copy of the state for a sink.
Snapshot take_snapshot(const World& world, long frame, double q_tilde);

class Run {
 public:
  /// Resolves the scene and builds the world; throws SceneError for bad input. Writes nothing.
  Run(const Scene& scene, const RunOptions& options);

  /// Runs to the end (or until settled, or a numerical failure) and writes the outputs into
  /// out_dir, which must exist. Returns the summary (also written as summary.json).
  nlohmann::json execute(const std::string& out_dir, const std::vector<SnapshotSink*>& sinks = {},
                         const std::function<void(const Progress&)>& progress = {});

  const World& world() const { return *world_; }
  const Recorder& recorder() const { return *recorder_; }
  const Scene& scene() const { return scene_; }
  const Model& model() const { return model_; }
  const BedInfo& bed() const { return bed_; }
  /// Asked every 1024 steps: when it says so, the run ends there as interrupted (a signal, a
  /// user), finishing the sinks and writing everything computed so far, as at its end.
  void stop_when(std::function<bool()> requested) { stop_requested_ = std::move(requested); }

  /// The run failed numerically (the summary says where and why; outputs so far are written).
  bool failed() const { return failed_; }
  /// The run was stopped by stop_when() before its end (summary.json: status "interrupted").
  bool interrupted() const { return interrupted_; }
  /// Warnings about the scene (shown in the summary and on stderr).
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// What summary.json and stderr say of a window with no samples or fewer than two blocks.
  std::string window_warning(const SaturatedFlux& sat) const;

 private:
  nlohmann::json summary(double wall_seconds, const std::string& error,
                         const std::string& interruption) const;

  Scene scene_;
  Model model_;
  BedInfo bed_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Recorder> recorder_;
  std::vector<std::string> warnings_;
  bool failed_ = false, interrupted_ = false;
  std::function<bool()> stop_requested_;
};

}  // namespace saltation
