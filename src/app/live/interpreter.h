// The commands of a lesson (script.h) carried out on a live session: one at a time (the live
// view plays a lesson so, between its frames) or a whole script without a view.
#pragma once

#include <vector>

#include "app/live/script.h"
#include "app/live/session.h"

namespace saltation::live {

/// Carries out one command other than `run`; false for `quit`.
bool execute(Session& s, const ScriptCommand& c);

/// The simulated seconds of a `run` command.
double run_seconds(const ScriptCommand& c);

/// Runs a whole script on the session, without a view, until its end, `quit` or a signal; says
/// which. A numerical failure or any other error is thrown.
EndReason run_script(Session& s, const std::vector<ScriptCommand>& commands);

}  // namespace saltation::live
