// `saltation live SCENE`: an interactive session for teaching. The simulation runs on the main
// thread and is drawn into the terminal ~15 times per wall second (true-colour half blocks, or
// an inline PNG on kitty), with a status line and keys that change the wind, switch effects,
// perturb the bed, pause, zoom, record and snapshot (? shows them all). Without a terminal on
// stdin, or with --script FILE, it runs a scripted lesson instead and draws nothing (one command
// per line, below; examples in assets/lessons/); --script FILE --view plays the lesson in the live
// view, and the keys take over when it ends. On every way out (q, end of script, SIGINT, SIGTERM,
// SIGHUP) the terminal is restored and summary.json, timeseries.csv and profiles.csv are written.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace saltation {

/// The subcommand live, registered on the app; after app.parse(), parsed() says whether it was
/// chosen and run() runs it and returns the exit status.
class LiveCommand {
 public:
  bool parsed() const;
  int run() const;

  struct State;
  std::shared_ptr<State> state;
};

LiveCommand add_live_command(CLI::App& app);

}  // namespace saltation
