// The live session: a core::Run, open-ended, that the keys of the live view and the commands of
// a lesson act on. Switches act on the running World (World::set_lift and the others), so the
// grains, the wind's relaxed grain stress and the random numbers carry on. The session keeps
// the view (colour, overlays, zoom), the caption, the recordings, the snapshots and the log of
// what was done when, and adds its own block to summary.json.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/run.h"
#include "core/scene.h"
#include "core/sink.h"
#include "core/snapshot.h"

namespace saltation {
class TrajectorySink;
namespace render {
class Renderer;
}
}  // namespace saltation

namespace saltation::live {

using Clock = std::chrono::steady_clock;

constexpr double kLiftOn = 0.425;   // c_l of the paper: lift switched on in a scene without it
constexpr double kPerturbOn = 0.2;  // periodic perturbation probability when switched on

enum class EndReason { kQuit, kScriptEnd, kSignal, kHangup, kNumerical, kError };

/// How a signal ends the session: SIGHUP is a closed terminal, any other a signal.
EndReason end_by_signal(int signal);

class Session;

/// The session's frames from the run: to the recording under way and to the trajectory.
class SessionFrames final : public SnapshotSink {
 public:
  explicit SessionFrames(Session& s) : s_(s) {}
  void consume(Snapshot snapshot) override;
  void finish() override {}

 private:
  Session& s_;
};

#ifdef SALTATION_HAVE_RENDER
/// A renderer for one render table, remade when the table changes (colour, overlays, view, size).
/// The colour-range lock (key k) is the session's, not the table's: it carries over to a remade
/// renderer.
class RendererSlot {
 public:
  RendererSlot();
  ~RendererSlot();
  render::Renderer& get(const RenderSection& section);
  void lock_color_range(bool locked);

 private:
  RenderSection section_;
  std::unique_ptr<render::Renderer> renderer_;
  bool locked_ = true;  // the renderer's default
};
#endif

class Session {
 public:
  /// Builds the run (and settles its bed, or takes it from `bed_cache`; "" keeps none); the
  /// outputs go to `out`.
  Session(const Scene& scene, const std::string& bed_cache, std::filesystem::path out);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// `path` as trajectory_path() made it (a relative --trajectory lands in the output folder).
  void open_trajectory(const std::string& path);

  const World& world() const { return run_->world(); }
  const Model& model() const { return run_->model(); }
  const BedInfo& bed() const { return run_->bed(); }
  const std::vector<std::string>& warnings() const { return run_->warnings(); }
  double now() const;
  double q_tilde() const;
  const Effects& effects() const;

  // ---- Simulation ----

  /// Steps until the session time reaches `target`, the deadline passes or a signal comes;
  /// true when the target was reached.
  bool advance(double target, std::optional<Clock::time_point> deadline = std::nullopt);

  void set_shields(double theta, const std::string& how);
  void set_lift(double c);
  void set_feedback(bool on);
  void set_perturbation(double probability, std::optional<double> interval = std::nullopt);
  void set_perturbation_interval(double interval);
  void perturb(std::optional<double> probability);
  void toggle_lift();
  void toggle_feedback();
  void toggle_perturbation();

  // ---- View ----

  void set_color_by(const std::string& q);
  void set_overlays(const std::vector<std::string>& o);
  void cycle_color();
  void cycle_overlays();
  double full_width() const;
  double full_height() const;
  double view_width() const;
  /// aspect = frame height / frame width of the display.
  void zoom(double factor, double aspect);
  void reset_view();
  void pan(double dx, double dy, double aspect);

  // ---- Frames ----

  // s.caption stays empty: draw_full puts caption_ (scene or script) on the recorded frames and
  // snapshots, and the terminal's view goes without.
  Snapshot snapshot() const;
  /// A PNG of the current state at the scene's render size with the current view.
  std::string write_snapshot(const std::string& file);

  // Each recording is its own numbered sequence: DIR/recording_N/frames/frame_000000.png ...
  // with its manifest, and DIR/recording_N/recording_N.mp4 through ffmpeg (render::MovieWriter,
  // at render.playback_fps) when it stops or the session ends. N is the first number whose folder
  // is not there yet, so a second session into the same folder adds to it instead of mixing.
  void set_recording(bool on);
  bool recording() const;
  /// Frames of the recording under way (0 when none).
  long frames_recorded() const;
  /// The number N of the recording under way (recording_N), 0 when none.
  int recording_number() const;
  /// One line per finished recording: where its frames and movie went.
  const std::vector<std::string>& recording_reports() const { return recording_reports_; }

  // Key k: one colour range for the run (locked, the default) or each frame its own.
  void toggle_color_lock();
  bool color_locked() const { return color_locked_; }

  // The rule between the two sources of captions: a change of the scene's caption in force
  // (caption_at) replaces whatever shows; a script `caption` command replaces it in turn and
  // holds until the scene's caption next changes. No priorities to remember: the latest wins.
  void set_caption(const std::string& text);
  void follow_scene_caption();
  const std::string& caption() const { return caption_; }

  // ---- Status ----

  std::string effects_text() const;
  /// The line of the script's `print`: t, theta, u*, q~, airborne.
  std::string print_line() const;
  /// A message on the live view's third line, for a few seconds.
  void message(const std::string& text);
  std::string current_message() const;
  /// An entry of the session's log in summary.json, at the current time.
  void log(const std::string& action);

  // ---- Outputs ----

  /// Writes timeseries.csv, profiles.csv and summary.json, through the run, with the session's
  /// own block; ends the recording under way (its movie is made now) and the trajectory.
  nlohmann::json write_outputs(EndReason reason, const std::string& detail,
                               const std::string& mode);

  /// A frame of the run, at the run's frame times.
  void on_frame(Snapshot s);

  const std::filesystem::path& out() const { return out_; }
  double frame_dt() const { return frame_dt_; }
  const RenderSection& view() const { return view_; }

#ifdef SALTATION_HAVE_RENDER
  /// The current view at the scene's render size, with the caption.
  std::vector<std::uint8_t> draw_full(Snapshot s);
  /// The current view at another size (the terminal's), without the caption.
  const std::vector<std::uint8_t>& draw_sized(const Snapshot& s, int width, int height);
#endif

 private:
  struct Recording;

  bool wind_check(const char* what);
  std::string next_snapshot_name();
#ifdef SALTATION_HAVE_RENDER
  void start_recording();
  /// Ends the recording: its manifest, its movie; returns (and keeps) where they went.
  std::string stop_recording();
#endif
  void record_frame(const Snapshot& s);
  /// The session's block of summary.json: how it ran and ended, and what it made.
  nlohmann::json session_block(EndReason reason, const std::string& mode) const;
  /// The run hands frames to the session only while something takes them: no copies otherwise.
  void connect_frames();

  Scene scene_;
  std::filesystem::path out_;
  std::unique_ptr<Run> run_;
  SessionFrames frames_{*this};
  double frame_dt_ = 1.0 / 30;
  double lift_on_ = kLiftOn, perturb_on_ = kPerturbOn;
  long frames_recorded_ = 0;    // by the recordings that have stopped
  int recordings_started_ = 0;  // the last recording_N used
  nlohmann::json recordings_ = nlohmann::json::array();
  std::vector<std::string> recording_reports_;
  bool color_locked_ = true;
  nlohmann::json snapshots_ = nlohmann::json::array();
  nlohmann::json actions_ = nlohmann::json::array();
  int snapshot_count_ = 0;
  std::string caption_;        // shown on recorded frames and snapshots ("" = none)
  std::string scene_caption_;  // the scene's caption in force when last looked at
  bool has_scene_captions_ = false;
  std::unique_ptr<TrajectorySink> trajectory_;
  std::string trajectory_path_;
  RenderSection view_;
  std::string message_;
  Clock::time_point message_until_{};
#ifdef SALTATION_HAVE_RENDER
  RendererSlot full_, display_;
  std::unique_ptr<Recording> recording_;  // the one under way
#endif
};

}  // namespace saltation::live
