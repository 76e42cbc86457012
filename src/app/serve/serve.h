// `saltation serve SCENE`: the live session (app/live/session.h) in a web page, for a classroom
// projector. A second front end of the same Session as the terminal's `saltation live`: the
// simulation runs on the main thread; the server (server.h) runs on its own, sends the page the
// renderer's frames (PNG over a WebSocket, at the page's rate, a slow viewer skipping frames)
// and a JSON status, and hands the page's controls (control.h) back to the main thread, which
// carries them out between steps. The page (assets/serve/) is compiled into the binary.
// It binds 127.0.0.1 unless told otherwise and prints the URL with a 128-bit token; controls
// need it. On SIGINT, SIGTERM or SIGHUP it writes summary.json, timeseries.csv and profiles.csv
// as `live` does.
#pragma once

#include <memory>

namespace CLI {
class App;
}

namespace saltation {

/// The subcommand serve, registered on the app; after app.parse(), parsed() says whether it was
/// chosen and run() runs it and returns the exit status.
class ServeCommand {
 public:
  bool parsed() const;
  int run() const;

  struct State;
  std::shared_ptr<State> state;
};

ServeCommand add_serve_command(CLI::App& app);

}  // namespace saltation
