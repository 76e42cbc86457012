// `saltation live`: the session, its interactive view in the terminal and its scripts.
//
// The live session drives the same run loop as `saltation run` (core::Run, open-ended): the
// recorder samples on the same schedule and the outputs are the same files. Switches act on the
// running World (World::set_lift and the others), so the grains, the wind's relaxed grain stress
// and the random numbers carry on; the session adds its own block to summary.json.
#include "app/live/live.h"

#include <poll.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "app/live/script.h"
#include "app/live/terminal.h"
#include "app/replay/export.h"
#include "app/replay/trajectory.h"
#include "core/bed.h"
#include "core/errors.h"
#include "core/measure.h"
#include "core/model.h"
#include "core/output.h"
#include "core/run.h"
#include "core/scene.h"
#include "core/text.h"
#include "core/world.h"
#ifdef SALTATION_HAVE_RENDER
#include "render/frame_sink.h"
#include "render/movie_writer.h"
#include "render/png_io.h"
#include "render/renderer.h"
#endif

namespace saltation {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kShieldsStep = 0.005;  // one press of + or -
constexpr double kLiftOn = 0.425;       // c_l of the paper
constexpr double kPerturbOn = 0.2;      // periodic perturbation probability when switched on
constexpr int kStatusLines = 3;         // status, keys, message/caption
constexpr int kMinCols = 40, kMinRows = 8;
constexpr int kSupersample = 2;  // half-block frames: rendered 2x, averaged

const std::vector<std::vector<std::string>> kOverlayCycle = {
    {},
    {"wind"},
    {"wind", "h0"},
    {"concentration"},
    {"momentum"},
    {"wind", "concentration", "momentum", "h0"}};

}  // namespace

namespace {

// ---- Rendering helpers ---------------------------------------------------------------------

#ifdef SALTATION_HAVE_RENDER
/// A renderer for one render table, remade when the table changes (colour, overlays, view, size).
/// The colour-range lock (key k) is the session's, not the table's: it carries over to a remade
/// renderer.
class RendererSlot {
 public:
  render::Renderer& get(const RenderSection& section) {
    if (!renderer_ || render_to_json(section) != render_to_json(section_)) {
      renderer_.reset();
      renderer_ = std::make_unique<render::Renderer>(section);
      renderer_->lock_color_range(locked_);
      section_ = section;
    }
    return *renderer_;
  }
  void lock_color_range(bool locked) {
    locked_ = locked;
    if (renderer_) renderer_->lock_color_range(locked);
  }

 private:
  RenderSection section_;
  std::unique_ptr<render::Renderer> renderer_;
  bool locked_ = true;  // the renderer's default
};

/// Averages factor x factor blocks (RGB; alpha 255).
std::vector<std::uint8_t> downsample(const std::vector<std::uint8_t>& rgba, int width, int height,
                                     int factor) {
  const int w = width / factor, h = height / factor;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h * 4, 255);
  const int n = factor * factor;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < 3; ++k) {
        int sum = 0;
        for (int dy = 0; dy < factor; ++dy)
          for (int dx = 0; dx < factor; ++dx)
            sum +=
                rgba[(static_cast<std::size_t>(y * factor + dy) * width + (x * factor + dx)) * 4 +
                     k];
        out[(static_cast<std::size_t>(y) * w + x) * 4 + k] =
            static_cast<std::uint8_t>((sum + n / 2) / n);
      }
  return out;
}

std::vector<std::uint8_t> png_bytes(const std::vector<std::uint8_t>& rgba, int width, int height) {
  char name[] = "/tmp/saltation-live-XXXXXX";
  const int fd = ::mkstemp(name);
  if (fd < 0) return {};
  ::close(fd);
  std::vector<std::uint8_t> bytes;
  try {
    render::write_png(name, rgba, width, height);
    std::ifstream in(name, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::exception&) {
  }
  ::unlink(name);
  return bytes;
}
#endif

// ---- The session ---------------------------------------------------------------------------

struct LiveArgs {
  std::string scene;
  std::vector<std::string> sets;
  std::string out;
  std::string script;
  std::string trajectory;
  std::string bed_cache = default_bed_cache();
  bool no_bed_cache = false;
  std::string display = "auto";
  double redraw = 15;  // frames per wall second in the terminal
  bool view = false;   // draw the live view while a script runs
  bool check = false;  // only check the scene and the script
  bool quiet = false;
};

enum class EndReason { kQuit, kScriptEnd, kSignal, kHangup, kNumerical, kError };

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

class Session {
 public:
  Session(const Scene& scene, const LiveArgs& args, fs::path out)
      : scene_(scene), args_(args), out_(std::move(out)) {
    RunOptions options;
    options.bed_cache = args.no_bed_cache ? "" : args.bed_cache;
    options.open_ended = true;
    run_ = std::make_unique<Run>(scene_, options);
    lift_on_ = scene_.wind.lift > 0 ? scene_.wind.lift : kLiftOn;
    perturb_on_ =
        scene_.perturbation.probability > 0 ? scene_.perturbation.probability : kPerturbOn;
    view_ = scene_.render;
    view_.movie.clear();
    frame_dt_ = 1.0 / scene_.render.fps;
    start_ = Clock::now();
    has_scene_captions_ = std::any_of(scene_.events.begin(), scene_.events.end(),
                                      [](const Event& e) { return e.kind == EventKind::kCaption; });
    follow_scene_caption();  // a caption at t = 0 is there for a snapshot before any step
  }

  /// `path` as trajectory_path() made it (a relative --trajectory lands in the output folder).
  void open_trajectory(const std::string& path) {
    trajectory_path_ = path;
    trajectory_ = std::make_unique<TrajectorySink>(
        path, trajectory_header(scene_, model(), world().effects()));
    connect_frames();
  }

  const World& world() const { return run_->world(); }
  const Model& model() const { return run_->model(); }
  const BedInfo& bed() const { return run_->bed(); }
  const std::vector<std::string>& warnings() const { return run_->warnings(); }
  double now() const { return world().time(); }
  double q_tilde() const { return model().q_unit > 0 ? world().flux() / model().q_unit : 0.0; }
  const Effects& effects() const { return world().model().effects; }

  // ---- Simulation ----

  /// Steps until the session time reaches `target`, the deadline passes or a signal comes;
  /// true when the target was reached.
  bool advance(double target, std::optional<Clock::time_point> deadline = std::nullopt) {
    const bool reached = run_->advance_to(target, [&] {
      return term::pending_signal() != 0 || (deadline && Clock::now() >= *deadline);
    });
    follow_scene_caption();
    return reached;
  }

  void set_shields(double theta, const std::string& how) {
    if (!scene_.wind.enabled) {
      message("this scene has no [wind] table: no wind to change");
      return;
    }
    World& w = run_->world_mutable();
    w.set_shields(std::clamp(theta, 0.0, kMaxShields));  // the keys stop at the scene's bounds
    log(how + " theta = " + format("%.4g", w.theta()));
    message("wind: theta = " + format("%.4f", w.theta()) + ", u* = " + format("%.3f", w.u_star()) +
            " m/s");
  }

  void set_lift(double c) {
    if (!wind_check("lift")) return;
    if (c > 0 && scene_.wind.drag == DragLaw::kNone) {
      message("lift needs a drag law (wind.drag = none in this scene)");
      return;
    }
    if (c == effects().lift) return;
    run_->world_mutable().set_lift(c);
    log("lift c_l = " + format("%.4g", c));
    message(c > 0 ? "lift on (c_l = " + format("%.3f", c) + ")" : "lift off");
  }

  void set_feedback(bool on) {
    if (!wind_check("feedback")) return;
    if (scene_.wind.drag == DragLaw::kNone) {
      message("the feedback is the grains' drag on the wind: it needs a drag law");
      return;
    }
    if (on == effects().feedback) return;
    run_->world_mutable().set_feedback(on);
    log(std::string("feedback ") + (on ? "on" : "off"));
    message(std::string("grain-stress feedback ") + (on ? "on" : "off"));
  }

  void set_perturbation(double probability, std::optional<double> interval = std::nullopt) {
    const Perturbation& now = effects().perturbation;
    const double every = interval.value_or(now.interval);
    if (probability == now.probability && every == now.interval) return;
    run_->world_mutable().set_periodic_perturbation(probability, every);
    log("periodic perturbation c = " + format("%.3g", probability) + " every " +
        format("%.3g", every) + " s");
    message(probability > 0 ? "periodic perturbation on: c = " + format("%.2f", probability) +
                                  " every " + format("%.3g", every) + " s"
                            : "periodic perturbation off");
  }

  void set_perturbation_interval(double interval) {
    set_perturbation(effects().perturbation.probability, interval);
  }

  void perturb(std::optional<double> probability) {
    const double c =
        probability ? *probability
                    : (effects().perturbation.probability > 0 ? effects().perturbation.probability
                                                              : perturb_on_);
    const int lifted = run_->world_mutable().perturb(c);
    log("perturb c = " + format("%.3g", c) + ": " + std::to_string(lifted) + " grains lifted");
    message("perturbation: " + std::to_string(lifted) +
            " surface grains lifted (c = " + format("%.2f", c) + ")");
  }

  void toggle_lift() { set_lift(effects().lift > 0 ? 0.0 : lift_on_); }
  void toggle_feedback() { set_feedback(!effects().feedback); }
  void toggle_perturbation() {
    set_perturbation(effects().perturbation.probability > 0 ? 0.0 : perturb_on_);
  }

  // ---- View ----

  void set_color_by(const std::string& q) {
    view_.color_by = q;
    message("colour by " + q);
  }
  void set_overlays(const std::vector<std::string>& o) {
    view_.overlays = o;
    message("overlays: " + (o.empty() ? std::string("none") : join(o, ", ")));
  }
  void cycle_color() {
    auto it = std::find(kColorByNames.begin(), kColorByNames.end(), view_.color_by);
    const std::size_t k =
        it == kColorByNames.end() ? 0 : static_cast<std::size_t>(it - kColorByNames.begin()) + 1;
    set_color_by(kColorByNames[k % kColorByNames.size()]);
  }
  void cycle_overlays() {
    std::size_t k = 0;
    for (std::size_t i = 0; i < kOverlayCycle.size(); ++i)
      if (kOverlayCycle[i] == view_.overlays) k = i + 1;
    set_overlays(kOverlayCycle[k % kOverlayCycle.size()]);
  }
  double full_width() const { return model().width / model().d_mean; }
  double full_height() const { return model().height / model().d_mean; }
  double view_width() const { return view_.view_width > 0 ? view_.view_width : full_width(); }
  /// aspect = frame height / frame width of the display.
  void zoom(double factor, double aspect) {
    const double w = view_width();
    const double centre = view_.view_width > 0 ? view_.view_x + 0.5 * w : 0.5 * full_width();
    const double nw = std::max(5.0, w / factor);
    if (nw >= full_width() * 0.999) {
      reset_view();
      return;
    }
    view_.view_width = nw;
    view_.view_height = 0;
    view_.view_x = std::clamp(centre - 0.5 * nw, 0.0, full_width() - nw);
    view_.view_y = std::clamp(view_.view_y, 0.0, std::max(0.0, full_height() - nw * aspect));
    message("view: " + format("%.0f", nw) + " D wide from x = " + format("%.0f", view_.view_x) +
            " D");
  }
  void reset_view() {
    view_.view_x = view_.view_y = view_.view_width = view_.view_height = 0;
    message("view: the whole domain");
  }
  void pan(double dx, double dy, double aspect) {
    if (view_.view_width <= 0) {
      message("the whole domain is in view: zoom in first (z)");
      return;
    }
    const double w = view_.view_width, h = w * aspect;
    view_.view_x = std::clamp(view_.view_x + dx * 0.2 * w, 0.0, full_width() - w);
    view_.view_y = std::clamp(view_.view_y + dy * 0.2 * h, 0.0, std::max(0.0, full_height() - h));
    message("view: x = " + format("%.0f", view_.view_x) +
            " D, y = " + format("%.0f", view_.view_y) + " D");
  }

  // ---- Frames ----

  bool can_render() const {
#ifdef SALTATION_HAVE_RENDER
    return true;
#else
    return false;
#endif
  }

  // s.caption stays empty: draw_full puts caption_ (scene or script) on the recorded frames and
  // snapshots, and the terminal's view goes without.
  Snapshot snapshot() const {
    return take_snapshot(world(), run_->next_frame(), q_tilde());
  }

  /// A PNG of the current state at the scene's render size with the current view.
  std::string write_snapshot(const std::string& file) {
#ifdef SALTATION_HAVE_RENDER
    fs::path path = file.empty() ? out_ / next_snapshot_name() : fs::path(file);
    if (path.is_relative() && !file.empty()) path = out_ / path;
    std::error_code ec;
    if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
    Snapshot s = snapshot();
    std::vector<std::uint8_t> rgba = draw_full(s);
    render::write_png(path.string(), rgba, view_.width, view_.height);
    snapshots_.push_back({{"t", s.t}, {"file", path.string()}});
    log("snapshot " + path.string());
    message("snapshot: " + path.string());
    return path.string();
#else
    (void)file;
    message("built without the renderer: no snapshots");
    return "";
#endif
  }

  // Each recording is its own numbered sequence: DIR/recording_N/frames/frame_000000.png ...
  // with its manifest, and DIR/recording_N/recording_N.mp4 through ffmpeg (render::MovieWriter,
  // at render.playback_fps) when it stops or the session ends. N is the first number whose folder
  // is not there yet, so a second session into the same folder adds to it instead of mixing.
  void set_recording(bool on) {
    if (on == recording()) return;
#ifndef SALTATION_HAVE_RENDER
    if (on) {
      message("built without the renderer: no recording");
      return;
    }
#else
    log(std::string("record ") + (on ? "on" : "off"));
    if (on)
      start_recording();
    else
      message(stop_recording());
#endif
  }
  bool recording() const {
#ifdef SALTATION_HAVE_RENDER
    return recording_ != nullptr;
#else
    return false;
#endif
  }
  /// Frames of the recording under way (0 when none).
  long frames_recorded() const {
#ifdef SALTATION_HAVE_RENDER
    return recording_ ? recording_->frames : 0;
#else
    return 0;
#endif
  }
  /// The number N of the recording under way (recording_N), 0 when none.
  int recording_number() const {
#ifdef SALTATION_HAVE_RENDER
    return recording_ ? recording_->number : 0;
#else
    return 0;
#endif
  }
  /// One line per finished recording: where its frames and movie went.
  const std::vector<std::string>& recording_reports() const {
    return recording_reports_;
  }

  // Key k: one colour range for the run (locked, the default) or each frame its own.
  void toggle_color_lock() {
    color_locked_ = !color_locked_;
#ifdef SALTATION_HAVE_RENDER
    full_.lock_color_range(color_locked_);
    display_.lock_color_range(color_locked_);
#endif
    log(color_locked_ ? "colour range locked" : "colour range unlocked");
    message(color_locked_ ? "colour range locked: one range from now on (k: each frame its own)"
                          : "colour range unlocked: each frame takes its own (k locks it)");
  }
  bool color_locked() const {
    return color_locked_;
  }

  // The rule between the two sources of captions: a change of the scene's caption in force
  // (caption_at) replaces whatever shows; a script `caption` command replaces it in turn and
  // holds until the scene's caption next changes. No priorities to remember: the latest wins.
  void set_caption(const std::string& text) {
    caption_ = text;
    log("caption " + text);
  }
  void follow_scene_caption() {
    if (!has_scene_captions_) return;
    // Half a step early, as every time the session reaches: round-off must not lose a frame.
    std::string in_force = caption_at(scene_, now() + 0.5 * model().dt);
    if (in_force == scene_caption_) return;
    scene_caption_ = in_force;
    caption_ = std::move(in_force);
  }
  const std::string& caption() const {
    return caption_;
  }

  // ---- Status ----

  std::string effects_text() const {
    std::vector<std::string> on;
    for (const auto& e : world().effects()) {
      if (e.rfind("drag_", 0) == 0)
        on.push_back("drag");
      else if (e == "lift")
        on.push_back("lift");
      else if (e == "exposure")
        on.push_back("exposure");
      else if (e == "wind_feedback")
        on.push_back("feedback");
      else if (e == "perturbation")
        on.push_back("perturb c=" + format("%.2g", effects().perturbation.probability));
      else if (e == "events")
        on.push_back("events");
    }
    return on.empty() ? "none" : join(on, " ");
  }

  std::string print_line() const {
    char s[200];
    const double q = std::abs(q_tilde()) < 5e-7 ? 0.0 : q_tilde();  // no "-0.000000"
    std::snprintf(s, sizeof s, "t=%.4f theta=%.5f u*=%.4f q~=%.6f airborne=%d", now(),
                  world().theta(), world().u_star(), q, world().airborne());
    return s;
  }

  void message(const std::string& text) {
    message_ = text;
    message_until_ = Clock::now() + std::chrono::seconds(4);
  }
  std::string current_message() const {
    if (!message_.empty() && Clock::now() < message_until_) return message_;
    return "";
  }

  void log(const std::string& action) {
    actions_.push_back({{"t", now()}, {"action", action}});
  }

  // ---- Outputs ----

  /// Writes timeseries.csv, profiles.csv and summary.json, through the run, with the session's
  /// own block; ends the recording under way (its movie is made now) and the trajectory.
  json write_outputs(EndReason reason, const std::string& detail, const std::string& mode) {
    if (trajectory_) {
      try {
        trajectory_->finish();
      } catch (const std::exception& e) {
        run_->warn(e.what());
      }
    }
#ifdef SALTATION_HAVE_RENDER
    if (recording_) stop_recording();
#endif
    if (reason == EndReason::kNumerical || reason == EndReason::kError) run_->fail(detail);
    if (reason == EndReason::kSignal || reason == EndReason::kHangup)
      run_->interrupt(
          std::string(reason == EndReason::kHangup ? "the terminal was closed" : "a signal") +
          " at t = " + format("%.6g", now()) + " s");
    run_->add_to_summary("session", session_block(reason, mode));
    return run_->write_outputs(out_.string());
  }

  /// A frame of the run, at the run's frame times.
  void on_frame(Snapshot s) {
    follow_scene_caption();
    if (recording()) record_frame(s);
    if (trajectory_) trajectory_->consume(std::move(s));
  }

  const fs::path& out() const {
    return out_;
  }
  double frame_dt() const {
    return frame_dt_;
  }
  const RenderSection& view() const {
    return view_;
  }

#ifdef SALTATION_HAVE_RENDER
  /// The current view at the scene's render size, with the caption.
  std::vector<std::uint8_t> draw_full(Snapshot s) {
    s.caption = caption_;
    return full_.get(view_).draw(s);
  }
  /// The current view at another size (the terminal's), without the caption.
  const std::vector<std::uint8_t>& draw_sized(const Snapshot& s, int width, int height) {
    RenderSection section = view_;
    section.width = width;
    section.height = height;
    return display_.get(section).draw(s);
  }
#endif

 private:
  bool wind_check(const char* what) {
    if (scene_.wind.enabled) return true;
    message(std::string("this scene has no [wind] table: no ") + what);
    return false;
  }

  std::string next_snapshot_name() {
    char s[48];
    std::snprintf(s, sizeof s, "snapshot_%03d.png", ++snapshot_count_);
    return s;
  }

#ifdef SALTATION_HAVE_RENDER
  struct Recording {
    int number = 0;
    fs::path dir;                                // DIR/recording_N
    std::string ffmpeg, movie_path;              // "" when ffmpeg is not on PATH
    std::unique_ptr<render::MovieWriter> movie;  // started at the first frame
    std::string movie_error;
    long frames = 0;
    double t_start = 0, t_end = 0;
    nlohmann::ordered_json manifest = nlohmann::ordered_json::array();
  };

  void start_recording() {
    auto r = std::make_unique<Recording>();
    int n = recordings_started_;
    std::error_code ec;
    do r->dir = out_ / ("recording_" + std::to_string(++n));
    while (fs::exists(r->dir, ec));
    recordings_started_ = n;
    r->number = n;
    fs::create_directories(r->dir / "frames", ec);
    if (ec) {
      message("cannot record: cannot create " + (r->dir / "frames").string() + ": " + ec.message());
      return;
    }
    r->t_start = r->t_end = now();
    r->ffmpeg = render::MovieWriter::find_ffmpeg();
    if (!r->ffmpeg.empty())
      r->movie_path = (r->dir / ("recording_" + std::to_string(n) + ".mp4")).string();
    message("recording " + std::to_string(n) + " to " + r->dir.string() + "/ at " +
            format("%.3g", 1 / frame_dt_) + " frames per simulated s" +
            (r->ffmpeg.empty() ? " (ffmpeg not on PATH: frames only)"
                               : "; the movie is made when it stops"));
    recording_ = std::move(r);
    connect_frames();
  }

  /// Ends the recording: its manifest, its movie; returns (and keeps) where they went.
  std::string stop_recording() {
    std::unique_ptr<Recording> r = std::move(recording_);
    if (!r) return "";
    connect_frames();
    std::string movie_note;
    bool movie_written = false;
    if (r->movie && r->movie_error.empty()) {
      try {
        r->movie->close();
        movie_written = true;
      } catch (const std::exception& e) {
        r->movie_error = e.what();
      }
    }
    if (movie_written)
      movie_note = "movie " + r->movie_path;
    else if (!r->movie_error.empty())
      movie_note = "movie failed: " + r->movie_error;
    else if (r->ffmpeg.empty())
      movie_note = "no movie (ffmpeg not on PATH)";
    else
      movie_note = "no movie (no frames)";
    const nlohmann::ordered_json manifest = {
        {"width", view_.width},
        {"height", view_.height},
        {"fps", 1 / frame_dt_},
        {"playback_fps", scene_.render.playback_fps},
        {"movie", movie_written
                      ? nlohmann::ordered_json(fs::path(r->movie_path).filename().string())
                      : nlohmann::ordered_json()},
        {"movie_written", movie_written},
        {"frames", r->manifest}};
    std::ofstream(r->dir / "frames" / "manifest.json") << manifest.dump(2) << "\n";
    recordings_.push_back({{"folder", r->dir.string()},
                           {"frames", r->frames},
                           {"t_start", r->t_start},
                           {"t_end", r->t_end},
                           {"movie", movie_written ? json(r->movie_path) : json(nullptr)},
                           {"movie_status", movie_note}});
    frames_recorded_ += r->frames;
    std::string report = "recording " + std::to_string(r->number) + ": " +
                         std::to_string(r->frames) + " frames in " + (r->dir / "frames").string() +
                         "/, " + movie_note;
    recording_reports_.push_back(report);
    return report;
  }

  void record_frame(const Snapshot& s) {
    Recording& r = *recording_;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06ld.png", r.frames);
    std::vector<std::uint8_t> rgba = draw_full(s);
    render::write_png((r.dir / "frames" / name).string(), rgba, view_.width, view_.height);
    // The movie gets the same pixels; a failing ffmpeg costs the movie, not the frames.
    if (!r.movie_path.empty() && r.movie_error.empty()) {
      try {
        if (!r.movie)
          r.movie = std::make_unique<render::MovieWriter>(r.ffmpeg, r.movie_path, view_.width,
                                                          view_.height, scene_.render.playback_fps);
        r.movie->write(rgba.data());
      } catch (const std::exception& e) {
        r.movie_error = e.what();
        message("recording " + std::to_string(r.number) + ": movie failed: " + e.what());
      }
    }
    r.manifest.push_back({{"index", r.frames},
                          {"t", s.t},
                          {"q_tilde", s.q_tilde},
                          {"theta", s.theta},
                          {"file", name},
                          {"color_by", view_.color_by},
                          {"caption", caption_}});
    ++r.frames;
    r.t_end = s.t;
  }
#else
  void record_frame(const Snapshot&) {}
#endif

  /// The session's block of summary.json: how it ran and ended, and what it made.
  json session_block(EndReason reason, const std::string& mode) const {
    const char* ended = reason == EndReason::kQuit        ? "quit"
                        : reason == EndReason::kScriptEnd ? "end of script"
                        : reason == EndReason::kSignal    ? "signal"
                        : reason == EndReason::kHangup    ? "terminal closed"
                        : reason == EndReason::kNumerical ? "numerical failure"
                                                          : "error";
    const Effects& e = effects();
    return {{"mode", mode},
            {"ended", ended},
            {"actions", actions_},
            {"frames_recorded", frames_recorded_},
            {"recordings", recordings_},
            {"color_range_locked", color_locked_},
            {"snapshots", snapshots_},
            {"trajectory", trajectory_ ? json(trajectory_path_) : json(nullptr)},
            {"final",
             {{"lift", e.lift},
              {"feedback", e.feedback},
              {"perturbation_probability", e.perturbation.probability},
              {"perturbation_interval", e.perturbation.interval}}}};
  }

  /// The run hands frames to the session only while something takes them: no copies otherwise.
  void connect_frames() {
    if (recording() || trajectory_)
      run_->set_sinks({&frames_});
    else
      run_->set_sinks({});
  }

  Scene scene_;
  LiveArgs args_;
  fs::path out_;
  std::unique_ptr<Run> run_;
  SessionFrames frames_{*this};
  double frame_dt_ = 1.0 / 30;
  double lift_on_ = kLiftOn, perturb_on_ = kPerturbOn;
  long frames_recorded_ = 0;    // by the recordings that have stopped
  int recordings_started_ = 0;  // the last recording_N used
  json recordings_ = json::array();
  std::vector<std::string> recording_reports_;
  bool color_locked_ = true;
  json snapshots_ = json::array();
  json actions_ = json::array();
  int snapshot_count_ = 0;
  std::string caption_;        // shown on recorded frames and snapshots ("" = none)
  std::string scene_caption_;  // the scene's caption in force when last looked at
  bool has_scene_captions_ = false;
  std::unique_ptr<TrajectorySink> trajectory_;
  std::string trajectory_path_;
  RenderSection view_;
  std::string message_;
  Clock::time_point message_until_{};
  Clock::time_point start_;
#ifdef SALTATION_HAVE_RENDER
  RendererSlot full_, display_;
  std::unique_ptr<Recording> recording_;  // the one under way
#endif
};

void SessionFrames::consume(Snapshot snapshot) {
  s_.on_frame(std::move(snapshot));
}

// ---- Running script commands ---------------------------------------------------------------

/// Executes one non-run command. Returns false for quit.
bool execute(Session& s, const ScriptCommand& c) {
  double v = 0;
  if (c.name == "set") {
    const std::string& key = c.args[0];
    const std::string& value = c.args[1];
    if (key == "wind.shields") {
      parse_number(value, v);
      s.set_shields(v, "set");
    } else if (key == "wind.lift") {
      parse_number(value, v);
      s.set_lift(v);
    } else if (key == "wind.feedback") {
      s.set_feedback(*parse_bool(value));
    } else if (key == "perturbation.probability") {
      parse_number(value, v);
      s.set_perturbation(v);
    } else if (key == "perturbation.interval") {
      parse_number(value, v);
      s.set_perturbation_interval(v);
    } else if (key == "render.color_by") {
      s.set_color_by(value);
    } else if (key == "render.overlays") {
      s.set_overlays(split_overlays(value));
    }
  } else if (c.name == "perturb") {
    std::optional<double> p;
    if (!c.args.empty()) {
      parse_number(c.args[0], v);
      p = v;
    }
    s.perturb(p);
  } else if (c.name == "snapshot") {
    s.write_snapshot(c.args[0]);
  } else if (c.name == "record") {
    s.set_recording(c.args[0] == "on");
  } else if (c.name == "print") {
    std::printf("%s\n", s.print_line().c_str());
    std::fflush(stdout);
  } else if (c.name == "caption") {
    s.set_caption(c.args.empty() ? "" : c.args[0]);
  } else if (c.name == "quit") {
    return false;
  }
  return true;
}

/// Checks what a script asks of this scene and build, before anything runs.
void check_script(const std::vector<ScriptCommand>& cmds, const Scene& scene,
                  const std::string& source, bool can_render) {
  for (const auto& c : cmds) {
    const std::string where = source + ":" + std::to_string(c.line) + ": ";
    if (c.name == "set" && c.args[0].rfind("wind.", 0) == 0 && !scene.wind.enabled)
      throw std::runtime_error(where + c.args[0] + ": the scene has no [wind] table");
    if (c.name == "set" && c.args[0] == "wind.lift" && scene.wind.drag == DragLaw::kNone &&
        c.args[1] != "0")
      throw std::runtime_error(where +
                               "wind.lift: lift needs a drag law (the scene has wind.drag = none)");
    if ((c.name == "snapshot" || (c.name == "record" && c.args[0] == "on")) && !can_render)
      throw std::runtime_error(where + c.name + ": this build has no renderer");
  }
}

// ---- The interactive view ------------------------------------------------------------------

struct Layout {
  int cols = 0, rows = 0, frame_rows = 0;
  bool too_small = true;
};

Layout layout_for(const term::Size& size) {
  Layout l;
  l.cols = size.cols;
  l.rows = size.rows;
  l.frame_rows = size.rows - kStatusLines;
  l.too_small = size.cols < kMinCols || size.rows < kMinRows;
  return l;
}

/// color_locked: the live view's state of key k, shown in its help (none in --help).
std::vector<std::string> help_lines(double frame_dt, std::optional<bool> color_locked = {}) {
  return {
      "saltation live: keys",
      "",
      "+ = Up          wind up   (Shields number + " + format("%.3f", kShieldsStep) + ")",
      "- _ Down        wind down (Shields number - " + format("%.3f", kShieldsStep) + ")",
      "p               perturb the bed now",
      "l               lift on/off (c_l 0 <-> " + format("%.3f", kLiftOn) + ")",
      "f               grain-stress feedback on/off",
      "b               periodic perturbation on/off (c 0 <-> " + format("%.1f", kPerturbOn) + ")",
      "space           pause / resume",
      "n               one frame interval (1/render.fps = " + format("%.3g", frame_dt) +
          " s) while paused",
      "c               colour by: speed, vx, vy, height",
      std::string("k               colour range: locked (one for the run) / per frame") +
          (!color_locked   ? ""
           : *color_locked ? "; now locked"
                           : "; now per frame"),
      "o               overlays: none, wind, wind+h0, conc., momentum, all",
      "z Z 0           zoom in, zoom out, whole domain",
      "Left Right [ ]  pan sideways (zoomed in)",
      "PgUp PgDn { }   pan up and down (zoomed in)",
      "r               record on/off (each to DIR/recording_N/: frames, movie)",
      "s               snapshot PNG (DIR)",
      "? Esc           this help",
      "q Ctrl-C        quit (writes summary.json, timeseries.csv, ...)",
  };
}

class LiveView {
 public:
  LiveView(Session& s, const LiveArgs& args, term::Display display,
           std::vector<ScriptCommand> lesson)
      : s_(s), args_(args), display_(display), lesson_(std::move(lesson)) {}

  /// Runs until q, a signal or a closed terminal.
  EndReason run(int in_fd, int out_fd) {
    in_fd_ = in_fd;
    out_fd_ = out_fd;
    term::RawMode raw(in_fd, out_fd);
    resize();
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / args_.redraw));
    auto next_draw = Clock::now();
    rate_mark_ = {Clock::now(), s_.now()};
    EndReason reason = EndReason::kQuit;
    for (;;) {
      if (const int sig = term::pending_signal()) {
        reason = sig == SIGHUP ? EndReason::kHangup : EndReason::kSignal;
        break;
      }
      if (hangup_) {
        reason = EndReason::kHangup;
        break;
      }
      read_keys();
      if (quit_) break;
      if (term::take_resize()) resize();
      next_draw += period;
      const auto now = Clock::now();
      if (next_draw < now) next_draw = now;  // behind: no catching up
      if (!paused_) {
        step_lesson();
        if (quit_) break;
        const double target = run_until_ ? *run_until_ : std::numeric_limits<double>::infinity();
        if (s_.advance(target, next_draw) && run_until_) run_until_.reset();
      } else {
        wait_input(next_draw);
      }
      update_rate();
      draw();
    }
    if (display_ == term::Display::kKitty) term::write_all(out_fd_, term::kitty_clear());
    raw.restore();
    return reason;
  }

 private:
  void step_lesson() {
    while (!run_until_ && next_command_ < lesson_.size() && !quit_) {
      const ScriptCommand& c = lesson_[next_command_++];
      if (c.name == "run") {
        double v = 0;
        parse_number(c.args[0], v);
        run_until_ = s_.now() + v;
        lesson_status_ = "lesson line " + std::to_string(c.line) + ": run " + c.args[0] + " s";
      } else if (!execute(s_, c)) {
        quit_ = true;
      }
    }
    if (!run_until_ && next_command_ >= lesson_.size()) lesson_status_.clear();
  }

  void wait_input(Clock::time_point until) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    if (left <= 0) return;
    pollfd p{in_fd_, POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(left));
  }

  void read_keys() {
    char buf[256];
    for (;;) {
      pollfd p{in_fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0) break;
      if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {
        hangup_ = true;
        return;
      }
      const ssize_t n = ::read(in_fd_, buf, sizeof buf);
      if (n < 0) {
        if (errno == EINTR || errno == EAGAIN) break;
        hangup_ = true;
        return;
      }
      if (n == 0) break;
      decoder_.feed(buf, static_cast<std::size_t>(n));
      last_input_ = Clock::now();
    }
    if (Clock::now() - last_input_ > std::chrono::milliseconds(30)) decoder_.flush();
    while (auto key = decoder_.next()) on_key(*key);
  }

  double aspect() const {
    return layout_.cols > 0 ? (2.0 * layout_.frame_rows) / layout_.cols : 0.5;
  }

  void on_key(const term::Key& k) {
    using term::KeyCode;
    const char32_t c = k.code == KeyCode::kChar ? k.ch : 0;
    if (help_ && (k.code == KeyCode::kEscape || c == '?')) {
      help_ = false;
      return;
    }
    if (c == 'q' || c == 3 /* Ctrl-C */) {
      quit_ = true;
    } else if (c == '+' || c == '=' || k.code == KeyCode::kUp) {
      s_.set_shields(s_.world().theta() + kShieldsStep, "key");
    } else if (c == '-' || c == '_' || k.code == KeyCode::kDown) {
      s_.set_shields(s_.world().theta() - kShieldsStep, "key");
    } else if (c == 'p') {
      s_.perturb(std::nullopt);
    } else if (c == 'l') {
      s_.toggle_lift();
    } else if (c == 'f') {
      s_.toggle_feedback();
    } else if (c == 'b') {
      s_.toggle_perturbation();
    } else if (c == ' ') {
      paused_ = !paused_;
      s_.log(paused_ ? "pause" : "resume");
      s_.message(paused_ ? "paused (space resumes, n steps one frame)" : "running");
      rate_mark_ = {Clock::now(), s_.now()};
    } else if (c == 'n') {
      if (!paused_) {
        paused_ = true;
        s_.message("paused");
      } else {
        s_.advance(s_.now() + s_.frame_dt());
        s_.log("step one frame");
        s_.message("one frame: t = " + format("%.3f", s_.now()) + " s");
      }
    } else if (c == 'c') {
      s_.cycle_color();
    } else if (c == 'o') {
      s_.cycle_overlays();
    } else if (c == 'k') {
      s_.toggle_color_lock();
    } else if (c == 'z') {
      s_.zoom(1.5, aspect());
    } else if (c == 'Z') {
      s_.zoom(1 / 1.5, aspect());
    } else if (c == '0') {
      s_.reset_view();
    } else if (c == '[' || k.code == KeyCode::kLeft) {
      s_.pan(-1, 0, aspect());
    } else if (c == ']' || k.code == KeyCode::kRight) {
      s_.pan(1, 0, aspect());
    } else if (c == '{' || k.code == KeyCode::kPageUp) {
      s_.pan(0, 1, aspect());
    } else if (c == '}' || k.code == KeyCode::kPageDown) {
      s_.pan(0, -1, aspect());
    } else if (c == 'r') {
      s_.set_recording(!s_.recording());
    } else if (c == 's') {
      try {
        s_.write_snapshot("");
      } catch (const std::exception& e) {
        s_.message(std::string("snapshot failed: ") + e.what());
      }
    } else if (c == '?') {
      help_ = true;
    } else if (k.code == KeyCode::kEscape) {
      // nothing open
    } else if (c >= 32 && c < 127) {
      s_.message(std::string("key '") + static_cast<char>(c) + "' does nothing; ? shows the keys");
    }
  }

  void resize() {
    const auto size = term::terminal_size(out_fd_).value_or(
        term::terminal_size(in_fd_).value_or(term::Size{80, 24, 0, 0}));
    size_ = size;
    layout_ = layout_for(size);
    term::write_all(out_fd_, std::string(term::kReset) + std::string(term::kClearScreen));
    if (display_ == term::Display::kKitty) term::write_all(out_fd_, term::kitty_clear());
  }

  void update_rate() {
    const auto now = Clock::now();
    const double wall = std::chrono::duration<double>(now - rate_mark_.first).count();
    if (paused_) return;
    if (wall >= 1.0 || (rate_ < 0 && wall > 0.25)) {
      rate_ = (s_.now() - rate_mark_.second) / wall;
      rate_mark_ = {now, s_.now()};
    }
  }

  std::string status_line() const {
    std::string line =
        "t " + format("%.3f", s_.now()) + " s  theta " + format("%.4f", s_.world().theta()) +
        "  u* " + format("%.3f", s_.world().u_star()) + " m/s  q~ " + format("%.4f", s_.q_tilde()) +
        "  air " + std::to_string(s_.world().airborne()) + "  [" + s_.effects_text() + "]  ";
    if (paused_)
      line += "PAUSED";
    else
      line += rate_ >= 0 ? format("%.3g", rate_) + " sim-s/s" : std::string("- sim-s/s");
    line += s_.color_locked() ? "  range locked" : "  range per frame";
    if (s_.recording())
      line += "  REC #" + std::to_string(s_.recording_number()) + " " +
              std::to_string(s_.frames_recorded());
    return line;
  }

  void draw() {
    if (hangup_) return;
    std::string out(term::kSyncBegin);
    if (layout_.too_small) {
      out +=
          term::move_to(1) + std::string(term::kReset) + std::string(term::kClearLine) +
          term::fit("terminal too small (" + std::to_string(layout_.cols) + "x" +
                        std::to_string(layout_.rows) + "): enlarge to " + std::to_string(kMinCols) +
                        "x" + std::to_string(kMinRows) + " or press q",
                    layout_.cols);
      out += term::kSyncEnd;
      if (!term::write_all(out_fd_, out)) hangup_ = true;
      return;
    }
    const int cols = layout_.cols, frame_rows = layout_.frame_rows;
#ifdef SALTATION_HAVE_RENDER
    if (help_) {
      const auto lines = help_lines(s_.frame_dt(), s_.color_locked());
      int width = 0;
      for (const auto& l : lines) width = std::max(width, term::display_width(l));
      width = std::min(width + 4, cols);
      const int left = std::max(1, (cols - width) / 2 + 1);
      if (display_ == term::Display::kKitty) out += term::kitty_clear();
      out += std::string(term::kReset);
      for (int r = 0; r < frame_rows; ++r) {
        out += term::move_to(r + 1) + std::string(term::kClearLine);
        const int k = r - 1;
        if (k >= 0 && k < static_cast<int>(lines.size())) {
          out += term::move_to(r + 1, left) + "  " +
                 term::fit(lines[static_cast<std::size_t>(k)], width - 2);
        }
      }
    } else {
      const Snapshot snap = s_.snapshot();
      if (display_ == term::Display::kKitty) {
        int cw = size_.pixel_width > 0 ? size_.pixel_width / std::max(1, size_.cols) : 8;
        int ch = size_.pixel_height > 0 ? size_.pixel_height / std::max(1, size_.rows) : 16;
        cw = std::max(cw, 1);
        ch = std::max(ch, 1);
        int w = cols * cw, h = frame_rows * ch;
        if (w > 1600) {
          h = h * 1600 / w;
          w = 1600;
        }
        const auto& rgba = s_.draw_sized(snap, w, h);
        out += term::kitty_image(png_bytes(rgba, w, h), cols, frame_rows);
      } else {
        const int w = cols * kSupersample, h = 2 * frame_rows * kSupersample;
        const auto small = downsample(s_.draw_sized(snap, w, h), w, h, kSupersample);
        out += term::half_blocks(small.data(), cols, 2 * frame_rows, 1);
      }
    }
#else
    out += term::move_to(1) + "built without the renderer: no frames";
#endif
    std::string third = s_.current_message();
    if (third.empty()) third = s_.caption().empty() ? lesson_status_ : "\u00bb " + s_.caption();
    if (third.empty() && !lesson_status_.empty()) third = lesson_status_;
    const std::string keys =
        "q quit  ? help  +/- wind  p perturb  l lift  f feedback  b periodic  space pause  n step  "
        "c colour  k range lock  o overlays  z/Z zoom  [ ] pan  r record  s snapshot";
    out += std::string(term::kReset);
    out += term::move_to(frame_rows + 1) + "\x1b[1m" + term::fit(status_line(), cols) +
           std::string(term::kReset) + std::string(term::kClearLine);
    out += term::move_to(frame_rows + 2) + "\x1b[2m" + term::fit(keys, cols) +
           std::string(term::kReset) + std::string(term::kClearLine);
    out += term::move_to(frame_rows + 3) + term::fit(third, cols) + std::string(term::kClearLine);
    out += term::kSyncEnd;
    if (!term::write_all(out_fd_, out)) hangup_ = true;
  }

  Session& s_;
  LiveArgs args_;
  term::Display display_;
  std::vector<ScriptCommand> lesson_;
  std::size_t next_command_ = 0;
  std::optional<double> run_until_;
  std::string lesson_status_;
  int in_fd_ = 0, out_fd_ = 1;
  term::Size size_;
  Layout layout_;
  term::KeyDecoder decoder_;
  Clock::time_point last_input_{};
  bool quit_ = false, paused_ = false, help_ = false, hangup_ = false;
  std::pair<Clock::time_point, double> rate_mark_;
  double rate_ = -1;
};

// ---- live ----------------------------------------------------------------------------------

std::string read_all(std::istream& in) {
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int live_command(const LiveArgs& a) {
  const bool stdin_tty = ::isatty(STDIN_FILENO);
  const bool scripted = !a.script.empty() || !stdin_tty;
  // 1. Input: the scene and the script, all checked before anything is made.
  Scene scene;
  std::vector<ScriptCommand> commands;
  std::string script_source;
  try {
    scene = load_scene(a.scene, a.sets);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "saltation: %s\n", e.what());
    return kExitBadInput;
  }
  try {
    if (!a.script.empty()) {
      std::ifstream in(a.script);
      if (!in) throw std::runtime_error(a.script + ": cannot read the script");
      script_source = a.script;
      commands = parse_script(read_all(in), script_source);
    } else if (!stdin_tty) {
      script_source = "<stdin>";
      commands = parse_script(read_all(std::cin), script_source);
    }
#ifdef SALTATION_HAVE_RENDER
    const bool can_render = true;
#else
    const bool can_render = false;
#endif
    check_script(commands, scene, script_source, can_render);
    if (a.check) {
      std::fprintf(stderr, "saltation live: %s and %s are valid (%zu commands)\n", a.scene.c_str(),
                   script_source.empty() ? "no script" : script_source.c_str(), commands.size());
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation live: %s\n", e.what());
    return kExitBadInput;
  }
  const bool show = !scripted || (a.view && stdin_tty && ::isatty(STDOUT_FILENO));
  term::Display display = term::detect_display();
  if (a.display == "blocks") display = term::Display::kBlocks;
  if (a.display == "kitty") display = term::Display::kKitty;
  if (show) {
#ifndef SALTATION_HAVE_RENDER
    std::fprintf(stderr,
                 "saltation live: built without the renderer: no live view (use --script)\n");
    return kExitFailure;
#endif
    const auto size = term::terminal_size(STDOUT_FILENO)
                          .value_or(term::terminal_size(STDIN_FILENO).value_or(term::Size{}));
    if (size.cols < kMinCols || size.rows < kMinRows) {
      std::fprintf(stderr,
                   "saltation live: the terminal is too small: %dx%d (columns x rows); the live "
                   "view needs at "
                   "least %dx%d. Enlarge it, or run a lesson without a view (--script FILE)\n",
                   size.cols, size.rows, kMinCols, kMinRows);
      return kExitBadInput;
    }
  }
  // 2. The world (the bed may take a while to settle the first time).
  std::unique_ptr<Session> session;
  const fs::path out = a.out.empty() ? fs::path("out") / (scene.name + "-live") : fs::path(a.out);
  try {
    // Bad input too, said before the bed: a trajectory that cannot be written.
    const std::string trajectory =
        a.trajectory.empty() ? "" : trajectory_path(a.trajectory, out.string());
    if (!a.quiet)
      std::fprintf(stderr, "saltation live: preparing %s (bed of %d grains)\n", scene.name.c_str(),
                   scene.grains.count);
    std::error_code ec;
    session = std::make_unique<Session>(scene, a, out);
    fs::create_directories(out, ec);
    if (ec) {
      std::fprintf(stderr, "saltation live: cannot create output folder %s: %s\n", out.c_str(),
                   ec.message().c_str());
      return kExitBadInput;
    }
    if (!trajectory.empty()) session->open_trajectory(trajectory);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation live: %s\n", e.what());
    return exit_status(e);
  }
  for (const auto& w : session->warnings())
    std::fprintf(stderr, "saltation: warning: %s\n", w.c_str());
  if (!a.quiet)
    std::fprintf(stderr,
                 "saltation live: N = %zu mobile + %zu floor grains, dt = %.3g s, theta = %.4g\n",
                 session->world().grains().mobile(), session->world().grains().n_fixed,
                 session->model().dt, session->world().theta());
  // 3. The session.
  term::install_signal_handlers();
  EndReason reason = EndReason::kScriptEnd;
  std::string detail;
  const std::string mode = show ? (scripted ? "lesson" : "interactive") : "script";
  try {
    if (show) {
      LiveView view(*session, a, display, commands);
      reason = view.run(STDIN_FILENO, STDOUT_FILENO);
    } else {
      for (const ScriptCommand& c : commands) {
        if (term::pending_signal()) break;
        if (c.name == "run") {
          double v = 0;
          parse_number(c.args[0], v);
          session->log("run " + c.args[0]);
          if (!session->advance(session->now() + v)) break;
        } else if (!execute(*session, c)) {
          reason = EndReason::kQuit;
          break;
        }
      }
      if (const int sig = term::pending_signal())
        reason = sig == SIGHUP ? EndReason::kHangup : EndReason::kSignal;
    }
  } catch (const NumericalError& e) {
    reason = EndReason::kNumerical;
    detail = e.what();
  } catch (const std::exception& e) {
    reason = EndReason::kError;
    detail = e.what();
  }
  json summary;
  try {
    summary = session->write_outputs(reason, detail, mode);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation live: cannot write the outputs: %s\n", e.what());
    return kExitFailure;
  }
  // After the terminal is restored: the live view only had the status line to say it.
  if (!a.quiet)
    for (const std::string& report : session->recording_reports())
      std::fprintf(stderr, "saltation live: %s\n", report.c_str());
  // A closed terminal shows up either as SIGHUP or, when the session notices first, as a failed
  // read or write on it: both are a hang-up (reported and exited as SIGHUP).
  if (reason == EndReason::kHangup)
    std::fprintf(stderr,
                 "saltation live: ended: the terminal was closed (hang-up, SIGHUP) at t = %.3f s; "
                 "outputs so far in %s/\n",
                 session->now(), out.c_str());
  else if (reason == EndReason::kSignal)
    std::fprintf(stderr, "saltation live: ended by %s at t = %.3f s; outputs so far in %s/\n",
                 term::signal_name(term::pending_signal()).c_str(), session->now(), out.c_str());
  else if (reason == EndReason::kNumerical)
    std::fprintf(stderr,
                 "saltation live: %s\nsaltation live: outputs up to the failure are in %s/\n",
                 detail.c_str(), out.c_str());
  else if (reason == EndReason::kError)
    std::fprintf(stderr, "saltation live: %s\nsaltation live: outputs so far are in %s/\n",
                 detail.c_str(), out.c_str());
  else if (!a.quiet)
    std::fprintf(stderr, "saltation live: t = %.3f s simulated in %.1f s; outputs in %s/\n",
                 session->now(), summary["wall_seconds"].get<double>(), out.c_str());
  switch (reason) {
    case EndReason::kNumerical:
      return kExitNumerical;
    case EndReason::kError:
      return kExitFailure;
    case EndReason::kSignal:
      return 128 + term::pending_signal();
    case EndReason::kHangup:
      return 128 + SIGHUP;
    default:
      return 0;
  }
}

}  // namespace

// ---- Registration --------------------------------------------------------------------------

struct LiveCommand::State {
  LiveArgs live;
  CLI::App* live_app = nullptr;
};

bool LiveCommand::parsed() const {
  return state && state->live_app->parsed();
}

int LiveCommand::run() const {
  return live_command(state->live);
}

LiveCommand add_live_command(CLI::App& app) {
  LiveCommand c;
  c.state = std::make_shared<LiveCommand::State>();
  auto& st = *c.state;

  CLI::App* live = app.add_subcommand(
      "live",
      "Interactive session in the terminal: live view, keys (? for help), scripted lessons "
      "(--script FILE, or commands on stdin when it is not a terminal)");
  live->add_option("scene", st.live.scene, "Scene file (TOML), e.g. assets/scenes/onset.toml")
      ->required();
  live->add_option("--set", st.live.sets,
                   "Override a scene key, e.g. --set wind.shields=0.05 (repeatable)");
  live->add_option("--out", st.live.out, "Output folder (default: out/<scene name>-live/)");
  live->add_option(
      "--script", st.live.script,
      "Lesson file: one command per line (set KEY VALUE, perturb, run SECONDS, snapshot FILE, "
      "record on|off, print, caption TEXT, quit); see assets/lessons/");
  live->add_flag("--view", st.live.view,
                 "With --script in a terminal: play the lesson in the live view");
  live->add_flag("--check", st.live.check, "Only check the scene and the script, then exit");
  live->add_option(
      "--trajectory", st.live.trajectory,
      "Record the grain states at render.fps into this file (for saltation render/export)");
  live->add_option("--display", st.live.display,
                   "auto, blocks (half blocks, any terminal) or kitty (inline PNG)")
      ->check(CLI::IsMember({"auto", "blocks", "kitty"}));
  live->add_option("--redraw", st.live.redraw, "Terminal frames per wall second (default 15)")
      ->check(CLI::Range(1.0, 60.0));
  live->add_option("--bed-cache", st.live.bed_cache, "Folder of settled beds to reuse");
  live->add_flag("--no-bed-cache", st.live.no_bed_cache, "Settle the bed anew and keep no copy");
  live->add_flag("-q,--quiet", st.live.quiet, "Print only errors (and the script's print lines)");
  {
    std::string keys = "\nKeys in the live view:\n";
    for (const auto& line : help_lines(1.0 / 30)) {
      if (line.empty() || line.rfind("saltation live", 0) == 0) continue;
      keys += "  " + line + "\n";
    }
    live->footer(keys);
  }
  st.live_app = live;

  return c;
}

}  // namespace saltation
