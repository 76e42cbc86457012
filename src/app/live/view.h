// The live view of `saltation live` in the terminal: the frame (half blocks, or an inline PNG on
// kitty) redrawn ~15 times per wall second, the status line, the key line and a line for
// messages and captions; the keys act on the session, and a lesson given with --view plays
// between the frames until it ends and the keys take over.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "app/live/script.h"
#include "app/live/session.h"
#include "app/live/terminal.h"

namespace saltation::live {

constexpr double kShieldsStep = 0.005;      // one press of + or -
constexpr int kMinCols = 40, kMinRows = 8;  // the smallest terminal the view draws in

/// The keys, as the help (?) shows them and `saltation live --help` lists them. color_locked:
/// the live view's state of key k, shown in its help (none in --help).
std::vector<std::string> help_lines(double frame_dt, std::optional<bool> color_locked = {});

/// Runs the view on the terminal (in_fd its keys, out_fd its screen) at `redraw` frames per
/// wall second, playing `lesson` first, until q, a signal or a closed terminal; the terminal is
/// restored on the way out.
EndReason run_view(Session& s, double redraw, term::Display display,
                   std::vector<ScriptCommand> lesson, int in_fd, int out_fd);

}  // namespace saltation::live
