// The live session (session.h). It drives the same run loop as `saltation run` (core::Run,
// open-ended): the recorder samples on the same schedule and the outputs are the same files.
#include "app/live/session.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>

#include "app/live/terminal.h"
#include "app/replay/trajectory.h"
#include "core/text.h"
#include "core/world.h"
#ifdef SALTATION_HAVE_RENDER
#include "render/movie_writer.h"
#include "render/png_io.h"
#include "render/renderer.h"
#endif

namespace saltation::live {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const std::vector<std::vector<std::string>> kOverlayCycle = {
    {},
    {"wind"},
    {"wind", "h0"},
    {"concentration"},
    {"momentum"},
    {"wind", "concentration", "momentum", "h0"}};

}  // namespace

EndReason end_by_signal(int signal) {
  return signal == SIGHUP ? EndReason::kHangup : EndReason::kSignal;
}

void SessionFrames::consume(Snapshot snapshot) {
  s_.on_frame(std::move(snapshot));
}

// ---- Renderers -----------------------------------------------------------------------------

#ifdef SALTATION_HAVE_RENDER
RendererSlot::RendererSlot() = default;
RendererSlot::~RendererSlot() = default;

render::Renderer& RendererSlot::get(const RenderSection& section) {
  if (!renderer_ || render_to_json(section) != render_to_json(section_)) {
    renderer_.reset();
    renderer_ = std::make_unique<render::Renderer>(section);
    renderer_->lock_color_range(locked_);
    section_ = section;
  }
  return *renderer_;
}

void RendererSlot::lock_color_range(bool locked) {
  locked_ = locked;
  if (renderer_) renderer_->lock_color_range(locked);
}

struct Session::Recording {
  int number = 0;
  fs::path dir;                                // DIR/recording_N
  std::string ffmpeg, movie_path;              // "" when ffmpeg is not on PATH
  std::unique_ptr<render::MovieWriter> movie;  // started at the first frame
  std::string movie_error;
  long frames = 0;
  double t_start = 0, t_end = 0;
  nlohmann::ordered_json manifest = nlohmann::ordered_json::array();
};
#endif

// ---- The session ---------------------------------------------------------------------------

Session::Session(const Scene& scene, const std::string& bed_cache, fs::path out)
    : scene_(scene), out_(std::move(out)) {
  RunOptions options;
  options.bed_cache = bed_cache;
  options.open_ended = true;
  run_ = std::make_unique<Run>(scene_, options);
  lift_on_ = scene_.wind.lift > 0 ? scene_.wind.lift : kLiftOn;
  perturb_on_ = scene_.perturbation.probability > 0 ? scene_.perturbation.probability : kPerturbOn;
  view_ = scene_.render;
  view_.movie.clear();
  frame_dt_ = 1.0 / scene_.render.fps;
  has_scene_captions_ = std::any_of(scene_.events.begin(), scene_.events.end(),
                                    [](const Event& e) { return e.kind == EventKind::kCaption; });
  follow_scene_caption();  // a caption at t = 0 is there for a snapshot before any step
}

Session::~Session() = default;

void Session::open_trajectory(const std::string& path) {
  trajectory_path_ = path;
  trajectory_ =
      std::make_unique<TrajectorySink>(path, trajectory_header(scene_, model(), world().effects()));
  connect_frames();
}

double Session::now() const {
  return world().time();
}
double Session::q_tilde() const {
  return model().q_unit > 0 ? world().flux() / model().q_unit : 0.0;
}
const Effects& Session::effects() const {
  return world().model().effects;
}

// ---- Simulation ----

bool Session::advance(double target, std::optional<Clock::time_point> deadline) {
  const bool reached = run_->advance_to(target, [&] {
    return term::pending_signal() != 0 || (deadline && Clock::now() >= *deadline);
  });
  follow_scene_caption();
  return reached;
}

void Session::set_shields(double theta, const std::string& how) {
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

void Session::set_lift(double c) {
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

void Session::set_feedback(bool on) {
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

void Session::set_perturbation(double probability, std::optional<double> interval) {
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

void Session::set_perturbation_interval(double interval) {
  set_perturbation(effects().perturbation.probability, interval);
}

void Session::perturb(std::optional<double> probability) {
  const double c =
      probability ? *probability
                  : (effects().perturbation.probability > 0 ? effects().perturbation.probability
                                                            : perturb_on_);
  const int lifted = run_->world_mutable().perturb(c);
  log("perturb c = " + format("%.3g", c) + ": " + std::to_string(lifted) + " grains lifted");
  message("perturbation: " + std::to_string(lifted) +
          " surface grains lifted (c = " + format("%.2f", c) + ")");
}

void Session::toggle_lift() {
  set_lift(effects().lift > 0 ? 0.0 : lift_on_);
}
void Session::toggle_feedback() {
  set_feedback(!effects().feedback);
}
void Session::toggle_perturbation() {
  set_perturbation(effects().perturbation.probability > 0 ? 0.0 : perturb_on_);
}

// ---- View ----

void Session::set_color_by(const std::string& q) {
  view_.color_by = q;
  message("colour by " + q);
}
void Session::set_overlays(const std::vector<std::string>& o) {
  view_.overlays = o;
  message("overlays: " + (o.empty() ? std::string("none") : join(o, ", ")));
}
void Session::cycle_color() {
  auto it = std::find(kColorByNames.begin(), kColorByNames.end(), view_.color_by);
  const std::size_t k =
      it == kColorByNames.end() ? 0 : static_cast<std::size_t>(it - kColorByNames.begin()) + 1;
  set_color_by(kColorByNames[k % kColorByNames.size()]);
}
void Session::cycle_overlays() {
  std::size_t k = 0;
  for (std::size_t i = 0; i < kOverlayCycle.size(); ++i)
    if (kOverlayCycle[i] == view_.overlays) k = i + 1;
  set_overlays(kOverlayCycle[k % kOverlayCycle.size()]);
}
double Session::full_width() const {
  return model().width / model().d_mean;
}
double Session::full_height() const {
  return model().height / model().d_mean;
}
double Session::view_width() const {
  return view_.view_width > 0 ? view_.view_width : full_width();
}
void Session::zoom(double factor, double aspect) {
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
void Session::reset_view() {
  view_.view_x = view_.view_y = view_.view_width = view_.view_height = 0;
  message("view: the whole domain");
}
void Session::pan(double dx, double dy, double aspect) {
  if (view_.view_width <= 0) {
    message("the whole domain is in view: zoom in first (z)");
    return;
  }
  const double w = view_.view_width, h = w * aspect;
  view_.view_x = std::clamp(view_.view_x + dx * 0.2 * w, 0.0, full_width() - w);
  view_.view_y = std::clamp(view_.view_y + dy * 0.2 * h, 0.0, std::max(0.0, full_height() - h));
  message("view: x = " + format("%.0f", view_.view_x) + " D, y = " + format("%.0f", view_.view_y) +
          " D");
}

// ---- Frames ----

Snapshot Session::snapshot() const {
  return take_snapshot(world(), run_->next_frame(), q_tilde());
}

std::string Session::write_snapshot(const std::string& file) {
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

void Session::set_recording(bool on) {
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
bool Session::recording() const {
#ifdef SALTATION_HAVE_RENDER
  return recording_ != nullptr;
#else
  return false;
#endif
}
long Session::frames_recorded() const {
#ifdef SALTATION_HAVE_RENDER
  return recording_ ? recording_->frames : 0;
#else
  return 0;
#endif
}
int Session::recording_number() const {
#ifdef SALTATION_HAVE_RENDER
  return recording_ ? recording_->number : 0;
#else
  return 0;
#endif
}

void Session::toggle_color_lock() {
  color_locked_ = !color_locked_;
#ifdef SALTATION_HAVE_RENDER
  full_.lock_color_range(color_locked_);
  display_.lock_color_range(color_locked_);
#endif
  log(color_locked_ ? "colour range locked" : "colour range unlocked");
  message(color_locked_ ? "colour range locked: one range from now on (k: each frame its own)"
                        : "colour range unlocked: each frame takes its own (k locks it)");
}

void Session::set_caption(const std::string& text) {
  caption_ = text;
  log("caption " + text);
}
void Session::follow_scene_caption() {
  if (!has_scene_captions_) return;
  // Half a step early, as every time the session reaches: round-off must not lose a frame.
  std::string in_force = caption_at(scene_, now() + 0.5 * model().dt);
  if (in_force == scene_caption_) return;
  scene_caption_ = in_force;
  caption_ = std::move(in_force);
}

// ---- Status ----

std::string Session::effects_text() const {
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

std::string Session::print_line() const {
  char s[200];
  const double q = std::abs(q_tilde()) < 5e-7 ? 0.0 : q_tilde();  // no "-0.000000"
  std::snprintf(s, sizeof s, "t=%.4f theta=%.5f u*=%.4f q~=%.6f airborne=%d", now(),
                world().theta(), world().u_star(), q, world().airborne());
  return s;
}

void Session::message(const std::string& text) {
  message_ = text;
  message_until_ = Clock::now() + std::chrono::seconds(4);
}
std::string Session::current_message() const {
  if (!message_.empty() && Clock::now() < message_until_) return message_;
  return "";
}

void Session::log(const std::string& action) {
  actions_.push_back({{"t", now()}, {"action", action}});
}

// ---- Outputs ----

json Session::write_outputs(EndReason reason, const std::string& detail, const std::string& mode) {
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

void Session::on_frame(Snapshot s) {
  follow_scene_caption();
  if (recording()) record_frame(s);
  if (trajectory_) trajectory_->consume(std::move(s));
}

#ifdef SALTATION_HAVE_RENDER
std::vector<std::uint8_t> Session::draw_full(Snapshot s) {
  s.caption = caption_;
  return full_.get(view_).draw(s);
}
const std::vector<std::uint8_t>& Session::draw_sized(const Snapshot& s, int width, int height) {
  RenderSection section = view_;
  section.width = width;
  section.height = height;
  return display_.get(section).draw(s);
}
#endif

bool Session::wind_check(const char* what) {
  if (scene_.wind.enabled) return true;
  message(std::string("this scene has no [wind] table: no ") + what);
  return false;
}

std::string Session::next_snapshot_name() {
  char s[48];
  std::snprintf(s, sizeof s, "snapshot_%03d.png", ++snapshot_count_);
  return s;
}

// ---- Recordings ----

#ifdef SALTATION_HAVE_RENDER
void Session::start_recording() {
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

std::string Session::stop_recording() {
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
      {"movie", movie_written ? nlohmann::ordered_json(fs::path(r->movie_path).filename().string())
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
  std::string report = "recording " + std::to_string(r->number) + ": " + std::to_string(r->frames) +
                       " frames in " + (r->dir / "frames").string() + "/, " + movie_note;
  recording_reports_.push_back(report);
  return report;
}

void Session::record_frame(const Snapshot& s) {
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
void Session::record_frame(const Snapshot&) {}
#endif

json Session::session_block(EndReason reason, const std::string& mode) const {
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

void Session::connect_frames() {
  if (recording() || trajectory_)
    run_->set_sinks({&frames_});
  else
    run_->set_sinks({});
}

}  // namespace saltation::live
