// `saltation live SCENE`: an interactive session for teaching. The simulation runs on the main
// thread and is drawn into the terminal ~15 times per wall second (true-colour half blocks, or
// an inline PNG on kitty), with a status line and keys that change the wind, switch effects,
// perturb the bed, pause, zoom, record and snapshot (? shows them all). Without a terminal on
// stdin, or with --script FILE, it runs a scripted lesson instead and draws nothing (one command
// per line, below; examples in assets/lessons/); --script FILE --view plays the lesson in the live
// view, and the keys take over when it ends. On every way out (q, end of script, SIGINT, SIGTERM,
// SIGHUP) the terminal is restored and summary.json, timeseries.csv and profiles.csv are written.
//
// Also here: `saltation render TRAJECTORY` (re-render recorded snapshots through the normal
// frame sink) and `saltation export TRAJECTORY --format xyz|vtk`.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace saltation {

/// The subcommands live, render and export, registered on the app; after app.parse(), parsed()
/// says whether one of them was chosen and run() runs it and returns the exit status.
class SessionCommands {
 public:
  bool parsed() const;
  int run() const;

  struct State;
  std::shared_ptr<State> state;
};

SessionCommands add_session_commands(CLI::App& app);

/// A scripted lesson, one command per line (blank lines and # comments ignored):
///   set KEY VALUE     wind.shields, wind.lift, wind.feedback, perturbation.probability,
///                     perturbation.interval, render.color_by, render.overlays (comma list)
///   perturb [C]       lift surface grains now (probability C; default the periodic one or 0.2)
///   run SECONDS       simulate that long
///   snapshot FILE     a PNG of the current state (relative to the output folder)
///   record on|off     a recording: DIR/recording_N/frames/ at render.fps (simulated time),
///                     and its movie DIR/recording_N/recording_N.mp4 when it stops
///   print             one status line on stdout: t, theta, u*, q~, airborne
///   caption [TEXT]    caption on the frames from now on (none without text)
///   quit              end here
struct ScriptCommand {
  int line = 0;
  std::string name;
  std::vector<std::string> args;  // words after the name (caption and snapshot: the rest as one)
};

/// Parses and checks a script; throws std::runtime_error "SOURCE:LINE: what is wrong".
std::vector<ScriptCommand> parse_script(const std::string& text, const std::string& source);

}  // namespace saltation
