// A whole run of a scene: build the bed and the world (no files yet), then step to the end while
// recording the time series, the profiles and the snapshots the sinks ask for, and write outputs.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/bed.h"
#include "core/measure.h"
#include "core/output.h"
#include "core/scene.h"
#include "core/sink.h"
#include "core/world.h"

namespace saltation {

/// Where a long run stands, for a progress line.
struct Progress {
  double t = 0, duration = 0;  // s simulated
  long steps = 0;
  double wall = 0;  // s since the run started
  double q_tilde = 0;
  int airborne = 0;
};

struct RunOptions {
  std::string bed_cache;  // folder of settled beds ("" = settle every time)
  /// No end time: the run goes on as long as it is driven (the live session). Frames are due
  /// from render.t_start to render.t_end (or for ever), and with measure.start < 0 the stationary
  /// window is the last 60% of the time reached when the outputs are written.
  bool open_ended = false;
  /// The caller attaches sinks that take the frames (rendering, a trajectory): a run of fixed
  /// length with no frame due (render.t_start at or past its end, or a window shorter than half a
  /// frame interval) is refused as bad input rather than leaving an empty frames/ folder.
  bool frames = false;
};

/// A run's state in the middle (the world, what the recorder holds, what is due next), kept to
/// go on from in another run: runs that differ only in events after it (the down branch's
/// ramps to different targets after the same hold) need not simulate it again.
struct RunState {
  World world;
  Recorder recorder;
  long next_out = 0, next_prof = 0, next_frame = 0;
  std::string origin;  // the run it was taken from (the caller's name for it)
};

/// Writes a kept state to `path` (atomically), for the runs of other processes: a sweep's hold,
/// shared beyond the sweep that made it.
void save_state(const RunState& state, const std::string& path, const std::string& tag);
/// Reads a state that this build wrote for `tag` into `state`, which must hold a world and a
/// recorder built from the same scene (their evolving parts are replaced). Returns "" when read;
/// else why not (no file, another build's or another tag's, damaged), and `state` is unchanged.
std::string load_state(const std::string& path, const std::string& tag, RunState& state);

/// The header of a checkpoint or state file, without reading it into a run (for `sweep --list`,
/// whatever build it runs): who wrote it and for what; `t` is the time a run's checkpoint reached
/// (meaningless for a state file). Nothing when there is no such file.
struct StateFileHeader {
  std::string commit, build_type, tag;
  double t = 0;
};
std::optional<StateFileHeader> read_state_header(const std::string& path);

/// Takes a copy of the state for a sink.
Snapshot take_snapshot(const World& world, long frame, double q_tilde);

/// The run loop. execute() runs a scene to its end; the live session instead drives the same
/// loop with advance_to() and switches effects on world_mutable() between calls. Either way the
/// recorder samples on the same schedule and write_outputs() writes the same files.
class Run {
 public:
  /// Resolves the scene and builds the world; throws SceneError for bad input. Writes nothing.
  Run(const Scene& scene, const RunOptions& options);

  /// Runs to the end (or until settled, or a numerical failure) and writes the outputs into
  /// out_dir, which must exist. Returns the summary (also written as summary.json).
  nlohmann::json execute(const std::string& out_dir, const std::vector<SnapshotSink*>& sinks = {},
                         const std::function<void(const Progress&)>& progress = {});

  /// execute() keeps a copy of the state when it reaches time t (s), which must come before the
  /// scene's first event (std::logic_error if one has acted by then): kept_state() after, and
  /// `kept` (if given) is called with it at once, while the run goes on (a sweep shares it then).
  void keep_state_at(double t, std::function<void(const RunState&)> kept = {}) {
    keep_at_ = t;
    on_kept_ = std::move(kept);
  }
  /// The state kept (empty when the run ended before that time), to be moved away.
  std::optional<RunState>& kept_state() { return kept_; }
  /// Goes on from `state`, taken from a run whose scene differs from this one only in events
  /// after the state's time (the caller vouches for that; the grains, dt and seed are checked):
  /// this scene's events replace the world's. Before execute(). The summary says where it
  /// resumed; its wall time and speed count this run's own steps. std::logic_error when the
  /// state cannot be this run's (or grains.csv would miss the part not simulated here).
  void resume(const RunState& state);

  /// execute() writes the run's state to `path` (atomically) every `every` seconds of wall time
  /// and when it is interrupted, for restore_checkpoint() after a kill or the end of a session.
  /// `tag` names the run for its caller (the scene and the run in a plan). Before execute().
  /// std::invalid_argument unless every > 0; std::logic_error for a run that renders frames or
  /// writes grains.csv: a checkpoint does not hold what those wrote before it.
  void checkpoint_to(std::string path, std::string tag, double every);
  /// Goes on from the checkpoint at `path` if this build wrote it for the run `tag`, before
  /// execute(): the steps after it, and so the outputs, are those the checkpointed run would have
  /// made, and the summary lists each restart (checkpoint_restarts). Returns "" when restored;
  /// else why not (no file, another build's or another run's, damaged), and the run is unchanged.
  std::string restore_checkpoint(const std::string& path, const std::string& tag);

  /// Steps until time t (s) is reached, doing everything due on the way: time-series rows,
  /// profile samples, frames for the sinks. `pause`, asked every 64 steps, can end it early.
  /// Returns true when t was reached; false when paused or (stop_when_settled) settled.
  /// Throws NumericalError.
  bool advance_to(double t, const std::function<bool()>& pause = {});
  /// The sinks that get the frames from now on (not owned; the caller finishes them).
  void set_sinks(std::vector<SnapshotSink*> sinks) { sinks_ = std::move(sinks); }
  /// The index the next frame will have.
  long next_frame() const { return next_frame_; }

  /// How the run ended, for the summary: status "failed" with the error, or "interrupted" with
  /// what stopped it (t_end says how far it got); otherwise "ok".
  void fail(const std::string& error);
  void interrupt(const std::string& why);
  /// Adds a key to summary.json (where the caller's own outputs went, say).
  void add_to_summary(const std::string& key, nlohmann::json value) {
    extra_[key] = std::move(value);
  }
  /// Adds a warning to the summary (a sink of the caller's that failed, say).
  void warn(const std::string& warning) { warnings_.push_back(warning); }
  /// Writes timeseries.csv, profiles.csv and summary.json (with the keys of add_to_summary) into
  /// out_dir, which must exist; returns the summary.
  nlohmann::json write_outputs(const std::string& out_dir);

  const World& world() const { return *world_; }
  /// For switches on the running world between advance_to() calls (Shields number, effects).
  World& world_mutable() { return *world_; }
  const Recorder& recorder() const { return *recorder_; }
  const Scene& scene() const { return scene_; }
  const Model& model() const { return model_; }
  const BedInfo& bed() const { return bed_; }
  /// Asked every 64 steps of execute(): when it says so, the run ends there as interrupted (a
  /// signal, a user), finishing the sinks and writing everything computed so far, as at its end.
  void stop_when(std::function<bool()> requested) { stop_requested_ = std::move(requested); }

  /// The run failed numerically (the summary says where and why; outputs so far are written).
  bool failed() const { return !error_.empty(); }
  /// The run was stopped before its end (summary.json: status "interrupted").
  bool interrupted() const { return !interruption_.empty(); }
  /// Warnings about the scene (shown in the summary and on stderr).
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// What summary.json and stderr say of a window with no samples or fewer than two blocks.
  std::string window_warning(const SaturatedFlux& sat) const;

 private:
  /// Everything due at the current time; false when the run has settled (stop_when_settled).
  bool due();
  /// Open-ended without measure.start: the stationary window is placed when the outputs are
  /// written (the last 60% of the time reached); until then profiles are taken from the start.
  bool window_at_end() const { return options_.open_ended && scene_.measure.start < 0; }
  nlohmann::json summary() const;
  void keep_state();
  // run_checkpoint.cpp, with restore_checkpoint. A checkpoint that cannot be written (a full
  // disk) costs the run nothing but a warning: it goes on, and the next one is tried as planned.
  void write_checkpoint();

  Scene scene_;
  RunOptions options_;
  Model model_;
  BedInfo bed_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Recorder> recorder_;
  std::unique_ptr<GrainsWriter> grains_out_;
  std::vector<SnapshotSink*> sinks_;
  std::vector<std::string> warnings_;
  std::string error_, interruption_;
  nlohmann::json extra_ = nlohmann::json::object();
  std::function<bool()> stop_requested_;
  long next_out_ = 0, next_prof_ = 0, next_frame_ = 0;
  long frame_limit_ = 0;  // frames 0 .. frame_limit_ - 1 are due
  std::optional<double> keep_at_;
  std::function<void(const RunState&)> on_kept_;
  std::optional<RunState> kept_;
  std::optional<nlohmann::json> resumed_;  // where the run went on from another's state
  std::optional<long> first_step_;         // the world's steps at the first step it made itself
  std::optional<std::chrono::steady_clock::time_point> started_;  // at this process's first step
  // Checkpoints: where and how often to write them; the wall time of the run's pieces before the
  // checkpoint it went on from (s), and where it went on from checkpoints.
  struct CheckpointPlan {
    std::string path, tag;
    double every = 0;  // s of wall time
  };
  std::optional<CheckpointPlan> checkpoint_;
  bool checkpoint_failed_ = false;  // warned of once
  double wall_before_ = 0;
  nlohmann::json restarts_ = nlohmann::json::array();
};

}  // namespace saltation
