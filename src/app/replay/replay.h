// `saltation render TRAJECTORY`: the recorded snapshots of a run (run or live --trajectory)
// through the normal frame sink again, with other render keys if asked, without simulating;
// `saltation export TRAJECTORY --format xyz|vtk`: the same snapshots as extended XYZ (OVITO,
// ASE) or legacy VTK polydata (ParaView).
#pragma once

#include <memory>

namespace CLI {
class App;
}

namespace saltation {

/// The subcommands render and export, registered on the app; after app.parse(), parsed() says
/// whether one of them was chosen and run() runs it and returns the exit status.
class ReplayCommands {
 public:
  bool parsed() const;
  int run() const;

  struct State;
  std::shared_ptr<State> state;
};

ReplayCommands add_replay_commands(CLI::App& app);

}  // namespace saltation
