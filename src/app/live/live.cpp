// `saltation live`: the command's options, and its run from the input to the exit status: the
// scene and the script checked before anything is made, the session built, then driven by the
// live view (view.h) or by the script alone (interpreter.h), and the outputs written on every
// way out.
#include "app/live/live.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "app/live/interpreter.h"
#include "app/live/script.h"
#include "app/live/session.h"
#include "app/live/terminal.h"
#include "app/live/view.h"
#include "app/replay/trajectory.h"
#include "core/bed.h"
#include "core/errors.h"
#include "core/scene.h"
#include "core/world.h"

namespace saltation {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using live::EndReason;
using live::kMinCols;
using live::kMinRows;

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
  std::unique_ptr<live::Session> session;
  const fs::path out = a.out.empty() ? fs::path("out") / (scene.name + "-live") : fs::path(a.out);
  try {
    // Bad input too, said before the bed: a trajectory that cannot be written.
    const std::string trajectory =
        a.trajectory.empty() ? "" : trajectory_path(a.trajectory, out.string());
    if (!a.quiet)
      std::fprintf(stderr, "saltation live: preparing %s (bed of %d grains)\n", scene.name.c_str(),
                   scene.grains.count);
    std::error_code ec;
    session = std::make_unique<live::Session>(scene, a.no_bed_cache ? "" : a.bed_cache, out);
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
    if (show)
      reason = live::run_view(*session, a.redraw, display, commands, STDIN_FILENO, STDOUT_FILENO);
    else
      reason = live::run_script(*session, commands);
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
    for (const auto& line : live::help_lines(1.0 / 30)) {
      if (line.empty() || line.rfind("saltation live", 0) == 0) continue;
      keys += "  " + line + "\n";
    }
    live->footer(keys);
  }
  st.live_app = live;

  return c;
}

}  // namespace saltation
