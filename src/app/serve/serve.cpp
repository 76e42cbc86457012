// `saltation serve` (serve.h): the options, the session, the server and the loop between them.
#include "app/serve/serve.h"

#include <sched.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "app/live/interpreter.h"
#include "app/live/rate_meter.h"
#include "app/live/session.h"
#include "app/live/terminal.h"
#include "app/serve/control.h"
#include "app/serve/server.h"
#include "core/bed.h"
#include "core/errors.h"
#include "core/scene.h"
#include "core/text.h"
#include "core/wind.h"
#include "core/world.h"
#include "serve/embedded_lessons.h"
#include "serve/embedded_page.h"
#ifdef SALTATION_HAVE_RENDER
#include "render/png_io.h"
#include "render/renderer.h"
#endif

namespace saltation {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using live::Clock;
using live::EndReason;
using live::Session;

struct ServeArgs {
  std::string scene;
  std::vector<std::string> sets;
  std::string out;
  std::string bind = "127.0.0.1";
  int port = 8080;
  bool allow_watchers = false;
  std::string size = "1280x384";
  double fps = 25;  // frames per wall second to the page
  std::string bed_cache = default_bed_cache();
  bool no_bed_cache = false;
  bool quiet = false;
};

/// The page, as compiled in: the only files the server serves.
std::map<std::string, serve::StaticFile> page_files() {
  return {{"index.html", {"text/html; charset=utf-8", serve::page::index_html}},
          {"app.js", {"text/javascript; charset=utf-8", serve::page::app_js}},
          {"style.css", {"text/css; charset=utf-8", serve::page::style_css}}};
}

/// The lessons the page can play: assets/lessons/, compiled in.
const std::map<std::string, std::string_view>& lesson_texts() {
  static const std::map<std::string, std::string_view> lessons = {
      {"onset", serve::lessons::onset_txt},
      {"hysteresis", serve::lessons::hysteresis_txt},
      {"effects", serve::lessons::effects_txt}};
  return lessons;
}

/// "20× slower than real time", from simulated seconds per wall second.
std::string speed_words(double rate) {
  if (rate <= 0) return "starting";
  if (std::abs(rate - 1) < 0.05) return "about real time";
  const double f = rate < 1 ? 1 / rate : rate;
  const std::string n = f >= 10 ? format("%.0f", f) : format("%.1f", f);
  return n + "\u00d7 " + (rate < 1 ? "slower" : "faster") + " than real time";
}

#ifdef SALTATION_HAVE_RENDER
/// Draws and encodes the page's frames on a thread of its own, with a renderer of its own (a GL
/// context is per thread), so the simulation's thread only takes the snapshot (a copy of the
/// grains). One frame at a time: the loop hands over the next only when this one is out.
class FrameWorker {
 public:
  struct Job {
    Snapshot snapshot;  // with the caption
    RenderSection view;
    bool color_locked = true;
    std::string status;
  };

  explicit FrameWorker(serve::Server& server)
      : server_(server), cores_(split_cores()), thread_([this] { loop(); }) {}
  ~FrameWorker() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }
  FrameWorker(const FrameWorker&) = delete;
  FrameWorker& operator=(const FrameWorker&) = delete;

  bool busy() const { return busy_.load() || server_.frame_in_flight(); }
  void submit(Job job) {
    {
      std::lock_guard lock(mutex_);
      job_ = std::move(job);
      busy_ = true;
    }
    wake_.notify_one();
  }

 private:
  void loop() {
    if (cores_)
      ::sched_setaffinity(0, sizeof(cpu_set_t), &*cores_);  // this thread's, and llvmpipe's
    live::RendererSlot renderer;  // made on this thread, at the first frame
    for (;;) {
      Job job;
      {
        std::unique_lock lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || job_.has_value(); });
        if (stop_) return;
        job = std::move(*job_);
        job_.reset();
      }
      try {
        renderer.lock_color_range(job.color_locked);
        const std::vector<std::uint8_t>& rgba = renderer.get(job.view).draw(job.snapshot);
        std::string png = render::encode_png(rgba.data(), job.view.width, job.view.height);
        server_.publish_frame([png = std::move(png)] { return png; }, std::move(job.status));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "saltation serve: frame not drawn: %s\n", e.what());
      }
      busy_ = false;
    }
  }

  /// Keeps the simulation's thread (the caller) on the core it runs on and gives the frames the
  /// others, so the two never share a core: woken on the simulation's core, the frame thread took
  /// its time from the simulation whenever the other core was busy (a sweep there: 16% slower).
  /// None (nothing pinned) with a single core.
  static std::optional<cpu_set_t> split_cores() {
    cpu_set_t allowed;
    CPU_ZERO(&allowed);
    const int here = ::sched_getcpu();
    if (::sched_getaffinity(0, sizeof allowed, &allowed) != 0 || CPU_COUNT(&allowed) < 2 ||
        here < 0 || !CPU_ISSET(here, &allowed))
      return std::nullopt;
    cpu_set_t mine;
    CPU_ZERO(&mine);
    CPU_SET(here, &mine);
    if (::sched_setaffinity(0, sizeof mine, &mine) != 0) return std::nullopt;
    CPU_CLR(here, &allowed);
    return allowed;
  }

  serve::Server& server_;
  std::optional<cpu_set_t> cores_;  // the frame thread's
  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<Job> job_;
  bool stop_ = false;
  std::atomic<bool> busy_{false};
  std::thread thread_;  // last: started when the rest is ready
};
#endif

class ServeLoop {
 public:
  ServeLoop(Session& s, const Scene& scene, serve::Server& server, double fps)
      : s_(s), scene_(scene), server_(server), fps_(fps) {}

  /// Runs until a signal.
  EndReason run() {
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / fps_));
    auto next = Clock::now();
    rate_.restart(s_.now(), s_.world().steps());
    for (;;) {
      if (const int sig = term::pending_signal()) return live::end_by_signal(sig);
      for (const serve::Incoming& in : server_.take()) apply(in);
      next += period;
      const auto now = Clock::now();
      if (next < now) next = now;  // behind: no catching up
      if (!paused_) {
        step_lesson();
        double target = std::numeric_limits<double>::infinity();
        if (speed_ > 0) {
          target =
              anchor_.second + speed_ * std::chrono::duration<double>(now - anchor_.first).count();
          // Too far behind the asked speed (the machine cannot): no sprint to catch up later.
          if (target - s_.now() > speed_ * 0.5) anchor_ = {now, s_.now()}, target = s_.now();
        }
        if (run_until_ && *run_until_ < target) target = *run_until_;
        if (s_.advance(target, next) && run_until_ && target == *run_until_) run_until_.reset();
      }
      idle_until(next);
      update_rate();
      const bool changed = s_.now() != drawn_t_ || view_changed_;
      if (changed && server_.viewers() > 0 && !frame_busy()) {
        send_frame();
      } else {
        server_.publish_status(status().dump());
      }
    }
  }

 private:
  /// Carries out the lesson's commands up to its next `run` (whose end the loop advances to).
  void step_lesson() {
    while (!run_until_ && next_command_ < lesson_.size()) {
      const ScriptCommand& c = lesson_[next_command_++];
      lesson_line_ = c.line;
      if (c.name == "run") {
        run_until_ = s_.now() + live::run_seconds(c);
      } else if (c.name == "print") {
        s_.message(s_.print_line());
      } else if (!live::execute(s_, c)) {
        next_command_ = lesson_.size();  // quit: the lesson ends, the session carries on
      }
    }
    if (!lesson_.empty() && !run_until_ && next_command_ >= lesson_.size()) {
      s_.log("lesson " + lesson_name_ + " ended");
      s_.message("lesson " + lesson_name_ + " ended: the controls are yours");
      lesson_.clear();
      lesson_name_.clear();
    }
  }

  void start_lesson(const std::string& name) {
    const auto it = lesson_texts().find(name);
    if (it == lesson_texts().end()) {
      std::string names;
      for (const auto& [n, text] : lesson_texts()) names += (names.empty() ? "" : ", ") + n;
      throw std::runtime_error("no lesson '" + name + "' (" + names + ")");
    }
    const std::string source = "assets/lessons/" + name + ".txt";
    std::vector<ScriptCommand> commands = parse_script(std::string(it->second), source);
    check_script(commands, scene_, source, true);
    lesson_ = std::move(commands);
    lesson_name_ = name;
    next_command_ = 0;
    run_until_.reset();
    s_.log("lesson " + name);
    s_.message("lesson " + name + " started");
    set_paused(false);
  }

  bool frame_busy() const {
#ifdef SALTATION_HAVE_RENDER
    return frames_.busy();
#else
    return true;
#endif
  }

  void idle_until(Clock::time_point until) {
    // Paused, or ahead of the asked speed: wait for the next frame or a control.
    while (Clock::now() < until && !term::pending_signal()) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
      if (left <= 0) break;
      server_.wait(static_cast<int>(std::min<long long>(left, 50)));
      auto in = server_.take();
      if (in.empty()) continue;
      for (const serve::Incoming& i : in) apply(i);
      break;
    }
  }

  void send_frame() {
#ifdef SALTATION_HAVE_RENDER
    FrameWorker::Job job{s_.snapshot(), s_.view(), s_.color_locked(), ""};
    job.snapshot.caption = s_.caption();
    drawn_t_ = s_.now();
    view_changed_ = false;
    ++frame_;
    job.status = status().dump();
    frames_.submit(std::move(job));
#endif
  }

  void set_paused(bool on) {
    if (on == paused_) return;
    paused_ = on;
    s_.log(paused_ ? "pause" : "resume");
    s_.message(paused_ ? "paused (step: one frame interval)" : "running");
    anchor_ = {Clock::now(), s_.now()};
    rate_.restart(s_.now(), s_.world().steps());
  }

  double aspect() const {
    return s_.view().width > 0 ? double(s_.view().height) / s_.view().width : 0.3;
  }

  void apply(const serve::Incoming& in) {
    std::string error;
    const std::optional<serve::Control> c = serve::parse_control(in.text, error);
    if (!c) {
      server_.reply(in.viewer, json{{"error", error}}.dump());
      return;
    }
    const std::string& cmd = c->cmd;
    json answer = {{"ok", cmd}};
    try {
      const Effects& e = s_.effects();
      if (cmd == "pause") {
        set_paused(c->on.value_or(!paused_));
      } else if (cmd == "resume") {
        set_paused(false);
      } else if (cmd == "step") {
        if (!paused_) {
          set_paused(true);
        } else {
          s_.advance(s_.now() + s_.frame_dt());
          s_.log("step one frame");
          s_.message("one frame: t = " + format("%.3f", s_.now()) + " s");
        }
      } else if (cmd == "speed") {
        speed_ = c->value;
        anchor_ = {Clock::now(), s_.now()};
        s_.log("speed " + (speed_ > 0 ? format("%.3g", speed_) : std::string("max")));
        s_.message(speed_ > 0 ? "speed: " + speed_words(speed_) + " at most"
                              : "speed: as fast as the machine goes");
      } else if (cmd == "lift") {
        if (!c->on || *c->on != (e.lift > 0)) s_.toggle_lift();
      } else if (cmd == "perturbation") {
        if (!c->on || *c->on != (e.perturbation.probability > 0)) s_.toggle_perturbation();
      } else if (cmd == "feedback" && !c->line) {
        s_.toggle_feedback();
      } else if (cmd == "color_lock") {
        if (!c->on || *c->on != s_.color_locked()) s_.toggle_color_lock();
      } else if (cmd == "zoom") {
        s_.zoom(c->value, aspect());
      } else if (cmd == "view_reset") {
        s_.reset_view();
      } else if (cmd == "pan") {
        s_.pan(c->value, c->value2, aspect());
      } else if (cmd == "lesson") {
        start_lesson(c->name);
      } else if (cmd == "lesson_stop") {
        if (!lesson_.empty()) {
          s_.log("lesson " + lesson_name_ + " stopped");
          s_.message("lesson " + lesson_name_ + " stopped");
        }
        lesson_.clear();
        lesson_name_.clear();
        run_until_.reset();
      } else if (cmd == "snapshot") {
        answer["snapshot"] = s_.write_snapshot("");
      } else if (c->line && c->line->name == "print") {
        answer["print"] = s_.print_line();
      } else if (c->line) {
        live::execute(s_, *c->line);
      }
    } catch (const std::exception& ex) {
      answer = {{"error", std::string(cmd) + ": " + ex.what()}};
    }
    answer["message"] = s_.current_message();
    view_changed_ = true;
    server_.reply(in.viewer, answer.dump());
  }

  void update_rate() {
    if (!paused_) rate_.update(s_.now(), s_.world().steps());
  }

  static json lesson_names() {
    json names = json::array();
    for (const auto& [n, text] : lesson_texts()) names.push_back(n);
    return names;
  }

  json status() const {
    const World& w = s_.world();
    const Effects& e = s_.effects();
    json profile = json::array();
    if (const WindProfile* wind = w.wind()) {
      // Heights above h0 spaced evenly in log z, from 0.05 D to the top of the domain.
      const double d = s_.model().d_mean, h0 = wind->h0();
      const double lo = 0.05 * d, hi = std::max(s_.model().height - h0, 2 * lo);
      constexpr int kPoints = 40;
      for (int i = 0; i < kPoints; ++i) {
        const double z = lo * std::pow(hi / lo, double(i) / (kPoints - 1));
        profile.push_back({z / d, wind->u(h0 + z), wind->u_log(h0 + z)});
      }
    }
    std::string words = paused_ ? "paused at t = " + format("%.3f", s_.now()) + " s"
                                : speed_words(rate_.rate() < 0 ? 0 : rate_.rate());
    if (!paused_ && speed_ > 0) words += " (speed limit " + format("%.3g", speed_) + ")";
    return {{"frame", frame_},
            {"t", s_.now()},
            {"steps", w.steps()},
            {"steps_per_s", rate_.steps_per_second()},
            {"theta", w.theta()},
            {"u_star", w.u_star()},
            {"q", s_.q_tilde()},
            {"airborne", w.airborne()},
            {"paused", paused_},
            {"speed", speed_},
            {"rate", rate_.rate()},
            {"status", words},
            {"effects",
             {{"lift", e.lift > 0},
              {"c_l", e.lift},
              {"feedback", e.feedback},
              {"perturbation", e.perturbation.probability > 0},
              {"text", s_.effects_text()}}},
            {"color_by", s_.view().color_by},
            {"overlays", s_.view().overlays},
            {"color_locked", s_.color_locked()},
            {"zoomed", s_.view().view_width > 0},
            {"recording", s_.recording()},
            {"recording_number", s_.recording_number()},
            {"frames_recorded", s_.frames_recorded()},
            {"message", s_.current_message()},
            {"caption", s_.caption()},
            {"viewers", server_.viewers()},
            {"lesson", lesson_.empty() ? json(nullptr)
                                       : json{{"name", lesson_name_},
                                              {"line", lesson_line_},
                                              {"commands", lesson_.size()},
                                              {"next", next_command_}}},
            {"lessons", lesson_names()},
            {"width", s_.view().width},
            {"height", s_.view().height},
            {"profile", profile}};
  }

  Session& s_;
  const Scene& scene_;
  serve::Server& server_;
  double fps_;
#ifdef SALTATION_HAVE_RENDER
  FrameWorker frames_{server_};
#endif
  bool paused_ = false, view_changed_ = true;
  double speed_ = 0;  // simulated seconds per wall second; 0 = as fast as it goes
  long frame_ = 0;
  double drawn_t_ = -1;
  std::pair<Clock::time_point, double> anchor_;
  live::RateMeter rate_;
  std::vector<ScriptCommand> lesson_;  // the lesson playing (empty: none)
  std::string lesson_name_;
  std::size_t next_command_ = 0;
  int lesson_line_ = 0;
  std::optional<double> run_until_;  // the end of the lesson's `run` under way
};

int serve_command(const ServeArgs& a) {
#ifndef SALTATION_HAVE_RENDER
  std::fprintf(stderr, "saltation serve: built without the renderer: no frames to serve\n");
  return kExitFailure;
#endif
  std::vector<std::string> sets = a.sets;
  const auto x = a.size.find('x');
  int width = 0, height = 0;
  if (x == std::string::npos || std::sscanf(a.size.c_str(), "%dx%d", &width, &height) != 2 ||
      width < 16 || height < 16 || width > 4096 || height > 4096) {
    std::fprintf(stderr,
                 "saltation serve: --size: expected WIDTHxHEIGHT in pixels from 16 to 4096, e.g. "
                 "1280x384 (got %s)\n",
                 a.size.c_str());
    return kExitBadInput;
  }
  // The frames are the scene's [render] settings at the page's size (what `run` would draw).
  sets.insert(sets.begin(),
              {"render.width=" + std::to_string(width), "render.height=" + std::to_string(height)});
  Scene scene;
  try {
    scene = load_scene(a.scene, sets);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "saltation: %s\n", e.what());
    return kExitBadInput;
  }
  const fs::path out = a.out.empty() ? fs::path("out") / (scene.name + "-serve") : fs::path(a.out);
  std::unique_ptr<Session> session;
  std::unique_ptr<serve::Server> server;
  serve::ServerOptions options;
  try {
    options.bind = a.bind;
    options.port = static_cast<unsigned short>(a.port);
    options.allow_watchers = a.allow_watchers;
    options.token = serve::random_token();
    // The address first: a port in use is said before the bed is settled.
    server = std::make_unique<serve::Server>(options, page_files(), [](std::string_view text) {
      std::string error;
      return serve::parse_control(text, error) ? std::string() : error;
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation serve: %s\n", e.what());
    return kExitBadInput;
  }
  try {
    if (!a.quiet)
      std::fprintf(stderr, "saltation serve: preparing %s (bed of %d grains)\n", scene.name.c_str(),
                   scene.grains.count);
    session = std::make_unique<Session>(scene, a.no_bed_cache ? "" : a.bed_cache, out);
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) {
      std::fprintf(stderr, "saltation serve: cannot create output folder %s: %s\n", out.c_str(),
                   ec.message().c_str());
      return kExitBadInput;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation serve: %s\n", e.what());
    return exit_status(e);
  }
  for (const auto& w : session->warnings())
    std::fprintf(stderr, "saltation: warning: %s\n", w.c_str());
  const bool any = a.bind == "0.0.0.0" || a.bind == "::";
  const std::string host =
      any ? "127.0.0.1" : (a.bind.find(':') != std::string::npos ? "[" + a.bind + "]" : a.bind);
  const std::string url = "http://" + host + ":" + std::to_string(server->port()) + "/";
  std::printf("%s?token=%s\n", url.c_str(), options.token.c_str());
  std::fflush(stdout);
  if (!a.quiet) {
    std::fprintf(stderr,
                 "saltation serve: open the URL above in a browser (the token in it gives "
                 "control)%s; Ctrl-C ends the session and writes the outputs to %s/\n",
                 a.allow_watchers ? (", " + url + " alone watches").c_str() : "", out.c_str());
    if (any)
      std::fprintf(stderr,
                   "saltation serve: listening on every address (--bind %s): other machines use "
                   "this one's address\n",
                   a.bind.c_str());
  }
  term::install_signal_handlers();
  EndReason reason = EndReason::kSignal;
  std::string detail;
  try {
    ServeLoop loop(*session, scene, *server, a.fps);
    reason = loop.run();
  } catch (const NumericalError& e) {
    reason = EndReason::kNumerical;
    detail = e.what();
  } catch (const std::exception& e) {
    reason = EndReason::kError;
    detail = e.what();
  }
  server.reset();  // no viewer waits on a session that is writing its outputs
  try {
    session->write_outputs(reason, detail, "serve");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation serve: cannot write the outputs: %s\n", e.what());
    return kExitFailure;
  }
  if (!a.quiet)
    for (const std::string& report : session->recording_reports())
      std::fprintf(stderr, "saltation serve: %s\n", report.c_str());
  switch (reason) {
    case EndReason::kNumerical:
      std::fprintf(stderr,
                   "saltation serve: %s\nsaltation serve: outputs up to the failure are in %s/\n",
                   detail.c_str(), out.c_str());
      return kExitNumerical;
    case EndReason::kError:
      std::fprintf(stderr, "saltation serve: %s\nsaltation serve: outputs so far are in %s/\n",
                   detail.c_str(), out.c_str());
      return kExitFailure;
    default:
      std::fprintf(stderr, "saltation serve: ended by %s at t = %.3f s; outputs in %s/\n",
                   term::signal_name(term::pending_signal()).c_str(), session->now(), out.c_str());
      return 128 + term::pending_signal();
  }
}

}  // namespace

// ---- Registration --------------------------------------------------------------------------

struct ServeCommand::State {
  ServeArgs args;
  CLI::App* app = nullptr;
};

bool ServeCommand::parsed() const {
  return state && state->app->parsed();
}

int ServeCommand::run() const {
  return serve_command(state->args);
}

ServeCommand add_serve_command(CLI::App& app) {
  ServeCommand c;
  c.state = std::make_shared<ServeCommand::State>();
  ServeArgs& a = c.state->args;
  CLI::App* serve = app.add_subcommand(
      "serve",
      "Live session in a web page (a classroom projector): prints a URL to open; the page shows "
      "the frames, has the controls and plots the flux live");
  serve->add_option("scene", a.scene, "Scene file (TOML), e.g. assets/scenes/onset.toml")
      ->required();
  serve->add_option("--set", a.sets,
                    "Override a scene key, e.g. --set wind.shields=0.05 (repeatable)");
  serve->add_option("--out", a.out, "Output folder (default: out/<scene name>-serve/)");
  serve->add_option("--port", a.port, "TCP port (default 8080; 0 picks a free one)")
      ->check(CLI::Range(0, 65535));
  serve->add_option("--bind", a.bind,
                    "Address to listen on (default 127.0.0.1, this machine only; 0.0.0.0 lets "
                    "other machines in)");
  serve->add_flag("--allow-watchers", a.allow_watchers,
                  "Let pages without the token watch (controls still need it)");
  serve->add_option("--size", a.size, "Frame size WIDTHxHEIGHT in pixels (default 1280x384)");
  serve->add_option("--fps", a.fps, "Frames per wall second to the page (default 25)")
      ->check(CLI::Range(1.0, 60.0));
  serve->add_option("--bed-cache", a.bed_cache, "Folder of settled beds to reuse");
  serve->add_flag("--no-bed-cache", a.no_bed_cache, "Settle the bed anew and keep no copy");
  serve->add_flag("-q,--quiet", a.quiet, "Print only the URL and errors");
  c.state->app = serve;
  return c;
}

}  // namespace saltation
